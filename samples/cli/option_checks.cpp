#include "option_checks.hpp"

#include <cmath>
#include <functional>
#include <sstream>

#include "commands.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/points.hpp"

namespace loopfield::cli {
namespace {

std::string number_text(double value) {
    std::ostringstream s;
    s << value;
    return s.str();
}

// Whether `parse` (std::stod, std::stol) reads the whole text, not a prefix of it.
template <class Parse>
bool reads_whole_text(const std::string& text, Parse parse) {
    std::size_t used = 0;
    try {
        parse(text, &used);
    } catch (const std::exception&) {
        return false;
    }
    return used == text.size();
}

bool read_number(const std::string& text, double& value) {
    return reads_whole_text(text, [&](const std::string& t, std::size_t* used) { value = std::stod(t, used); });
}

bool read_whole_number(const std::string& text, long& value) {
    return reads_whole_text(text, [&](const std::string& t, std::size_t* used) { value = std::stol(t, used); });
}

// A finite number that `accepts`, described as "RULE" ("> 0").
CLI::Validator number_where(const std::string& rule, std::function<bool(double)> accepts) {
    return CLI::Validator(
        [rule, accepts](std::string& text) -> std::string {
            double value = 0.0;
            if (read_number(text, value) && std::isfinite(value) && accepts(value)) return {};
            return text + " is not a number " + rule;
        },
        rule);
}

}  // namespace

CLI::Validator whole_number_at_least(long least) {
    const std::string rule = ">= " + std::to_string(least);
    return CLI::Validator(
        [least, rule](std::string& text) -> std::string {
            long value = 0;
            if (read_whole_number(text, value) && value >= least) return {};
            return text + " is not a whole number " + rule;
        },
        rule);
}

CLI::Validator number_above(double bound) {
    return number_where("> " + number_text(bound), [bound](double value) { return value > bound; });
}

CLI::Validator number_at_least(double bound) {
    return number_where(">= " + number_text(bound), [bound](double value) { return value >= bound; });
}

CLI::Validator number_between(double low, double high) {
    return number_where("in (" + number_text(low) + ", " + number_text(high) + ")",
                        [low, high](double value) { return value > low && value < high; });
}

CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            double value = 0.0;
            if (read_number(text, value) && std::isfinite(value)) return {};
            return text + " is not a finite number";
        },
        "finite");
}

CLI::Validator codec_name_check() {
    std::string names;
    for (Codec codec : all_codecs()) names += (names.empty() ? "" : ", ") + std::string(codec_name(codec));
    return CLI::Validator(
        [names](std::string& text) -> std::string {
            try {
                parse_codec(text);
                return {};
            } catch (const Error&) {
                return "unknown codec '" + text + "'; valid codecs: " + names;
            }
        },
        "{" + names + "}");
}

std::vector<glm::dvec3> parse_points_option(const std::string& option, const std::string& text) {
    try {
        return io::parse_points(text);
    } catch (const Error& e) {
        throw UsageError(option + ": " + e.what());
    }
}

CLI::Option* add_threads_option(CLI::App& command, int& threads, const std::string& what) {
    return command.add_option("--threads", threads, what + " (0: all cores)")
        ->check(whole_number_at_least(0))
        ->capture_default_str();
}

}  // namespace loopfield::cli
