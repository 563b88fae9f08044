// The option parsers a user's text reaches (CLI flags, the C ABI's and Python's option
// strings): parse_codec, parse_schedule_kind, parse_overlap, parse_fill, parse_phase,
// parse_placement, parse_vdb_domain (when the VDB part is built); and the flow line made
// from numbers (what --flowline and glTF give the bake): FlowLine::validate, length,
// points_along, points_at, place_blocks.
//
// Input: the first byte picks the parser, the rest is its text (or, for the flow line, the
// numbers). A name that parses must print back to a name that parses to the same value.
// (The CLI's own "x,y,z x,y,z" text parser is private to samples/cli and not fuzzed here.)
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "loopfield/bake.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/flowline.hpp"
#include "loopfield/schedule.hpp"
#if defined(LOOPFIELD_HAVE_OPENVDB)
#include "loopfield/io/vdb.hpp"
#endif

namespace {

using namespace loopfield;

template <class T, class Parse, class Print>
void round_trip(const std::string& text, Parse parse, Print print, const char* what) {
    T value;
    try {
        value = parse(text);
    } catch (const Error&) {
        return;
    }
    const std::string name = print(value);
    try {
        if (parse(name) != value) fuzz::bug(std::string(what) + ": '" + name + "' parses to another value");
    } catch (const Error&) {
        fuzz::bug(std::string(what) + ": the printed name '" + name + "' does not parse");
    }
}

void flow_line(fuzz::Bytes& in) {
    const int n = 1 + in.u8() % 64;          // points_along count
    const int count = 1 + in.u8() % 16;      // blocks
    const int block_size = 1 + in.u8() % 24;
    const int points = in.u8() % 17;
    FlowLine line;
    for (int i = 0; i < points; ++i) {
        const double x = in.f64(), y = in.f64(), z = in.f64();
        line.points.push_back({x, y, z});
    }
    std::vector<double> fractions;
    while (in.left() >= 8 && fractions.size() < 16) fractions.push_back(in.f64());
    try {
        line.validate();
    } catch (const Error&) {
        return;  // every other call must refuse this line too; not checked (each says so itself)
    }
    (void)line.length();
    try {
        (void)points_along(line, n);
    } catch (const Error&) {
    }
    try {
        (void)points_at(line, fractions);
    } catch (const Error&) {
    }
    // The known bug "flowline-inf-length" (core/bake/src/flowline.cpp:97-103, place_blocks): finite
    // points whose total length overflows to inf pass validate(); points_along then gives NaN
    // centres, and std::clamp passes NaN on to int() (UBSan float-cast-overflow).
    if (!std::isfinite(line.length()) && fuzz::skip("flowline-inf-length")) return;
    Grid grid;
    grid.dims = {24, 16, 12};
    grid.voxel_size = 0.5;
    try {
        (void)place_blocks(grid, line, count, block_size);
    } catch (const Error&) {
    }
    try {
        (void)place_blocks(grid, line, int(fractions.size()), block_size, fractions);
    } catch (const Error&) {
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::Bytes in(data, size);
    const unsigned which = in.u8() % 8;
    if (which == 7) {
        flow_line(in);
        return 0;
    }
    const std::string text = in.rest();
    switch (which) {
        case 0:
            round_trip<Codec>(text, parse_codec, [](Codec c) { return std::string(codec_name(c)); }, "codec");
            break;
        case 1:
            round_trip<ScheduleKind>(text, parse_schedule_kind, [](ScheduleKind k) { return std::string(to_string(k)); },
                                     "schedule");
            break;
        case 2:
            round_trip<Overlap>(text, parse_overlap, [](Overlap o) { return std::string(to_string(o)); }, "overlap");
            break;
        case 3:
            round_trip<Fill>(text, parse_fill, [](Fill f) { return std::string(to_string(f)); }, "fill");
            break;
        case 4:
            round_trip<Phase>(text, parse_phase, [](Phase p) { return std::string(to_string(p)); }, "phase");
            break;
        case 5:
            round_trip<Placement>(text, parse_placement, [](Placement p) { return std::string(to_string(p)); },
                                  "placement");
            break;
        case 6: {
#if defined(LOOPFIELD_HAVE_OPENVDB)
            io::VdbReadOptions o;
            try {
                io::parse_vdb_domain(text, o);
                if (o.domain == io::VdbDomainRule::user_box && o.box.empty())
                    fuzz::bug("parse_vdb_domain accepted an empty box '" + text + "'");
                (void)o.box.dims();  // what the reader sizes the dense domain by
                (void)o.box.describe();
            } catch (const Error&) {
            }
#endif
            break;
        }
    }
    return 0;
}
