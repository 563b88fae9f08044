// loopfield CLI — what an option's value may be. Validators are given at the option's definition:
// --help shows the allowed values, and a value outside them is a usage error naming the option and
// the value ("--threads: -3 is not a whole number >= 0").
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/vec3.hpp>

namespace loopfield::cli {

/// A whole number >= `least` (--help: "INT:>= 1").
CLI::Validator whole_number_at_least(long least);

/// A finite number > `bound` (--help: "FLOAT:> 0").
CLI::Validator number_above(double bound);

/// A finite number >= `bound` (--help: "FLOAT:>= 0").
CLI::Validator number_at_least(double bound);

/// A finite number strictly between `low` and `high` (--help: "FLOAT:in (0, 1)").
CLI::Validator number_between(double low, double high);

/// A finite number (--help: "FLOAT:finite"): NaN and Inf, which CLI11 reads as numbers, are refused.
CLI::Validator finite_number();

/// A codec name that parse_codec() takes (--help lists the codecs).
CLI::Validator codec_name_check();

/// The points of `option`'s "x,y,z x,y,z ..." text (io::parse_points); a malformed point is a
/// usage error naming the option ("--points: point '4,5' is not x,y,z").
std::vector<glm::dvec3> parse_points_option(const std::string& option, const std::string& text);

/// Adds --threads, a whole number >= 0 (0: all cores), to `command`.
CLI::Option* add_threads_option(CLI::App& command, int& threads, const std::string& what = "Worker threads");

}  // namespace loopfield::cli
