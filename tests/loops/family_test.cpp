// The projection on every field of the stationary family (tests/field/stationary_fields.hpp, the
// demo plume's settled part among them), at a size CI bakes in seconds: what docs/loops.md states
// of it holds on each field, not on one. The default's own figures over the family, at the bench's
// size, are in docs/loops.md (bench/loops).
#include <cstdio>
#include <map>
#include <string>

#include "loopfield/bake.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/io/file_source.hpp"
#include "loopfield/metrics.hpp"
#include "plume_field.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

constexpr int kLoop = 30, kFrames = 60;

struct Baked {
    LoopMetrics defaults, projected, projected_open;
};

// Each field baked once with each of the three options, measured against the frames it read.
const Baked& baked(const std::string& name) {
    static std::map<std::string, Baked> cache;
    if (auto it = cache.find(name); it != cache.end()) return it->second;
    for (const stationary::Field& field : stationary::family_with_plume()) {
        if (field.name != name) continue;
        const Grid grid{{24, 24, 48}, {0, 0, 0}, 1.0};
        const Sequence input = io::read_all(*field.make(grid, kFrames));
        auto measure = [&](bool project, FaceFlow faces) {
            BakeOptions o;
            o.schedule.loop = kLoop;
            o.blocks = 12;
            o.block_size = 8;
            o.flowline = field.flowline(input.grid);
            o.project = project;
            o.projection.faces = FaceFlows::all(faces);
            SequenceSource source(input);
            const BakePlan plan = plan_bake(source, o);
            const Sequence loop = bake_sequence(source, plan);
            const int start = plan.schedule().options().start;
            return measure_loop(input.grid, frame_pointers(loop),
                                frame_pointers(input, start, plan.required_frames() - start));
        };
        const Baked b{measure(false, FaceFlow::keep), measure(true, FaceFlow::keep), measure(true, FaceFlow::open)};
        for (const auto& [row, m] : {std::pair{"default", &b.defaults}, std::pair{"projected", &b.projected},
                                     std::pair{"projected, open", &b.projected_open}})
            std::printf("%-12s %-16s seam excess %.3f, prominence %.3f, detail %.3f, high-k %.3f, divergence %.3f "
                        "(inside %.3f, faces %.3f)\n",
                        name.c_str(), row, m->seam_excess, m->step_prominence, m->detail, m->high_k, m->divergence_ratio,
                        m->divergence_interior_ratio, m->divergence_faces_ratio);
        return cache[name] = b;
    }
    throw Error("no field " + name);
}

class Family : public ::testing::TestWithParam<std::string> {};

std::vector<std::string> names() {
    std::vector<std::string> n;
    for (const stationary::Field& f : stationary::family_with_plume()) n.push_back(f.name);
    return n;
}

}  // namespace

// Projected, the loop's divergence is at most the input's inside and in the outermost layer of
// voxels, with every face keeping its flux (the default) or open; and the projection adds no seam
// (seam excess and step prominence at most 0.05 above the unprojected loop's).
TEST_P(Family, TheProjectedLoopHasNoMoreDivergenceThanTheInputAnywhere) {
    const Baked& b = baked(GetParam());
    for (const LoopMetrics* m : {&b.projected, &b.projected_open}) {
        EXPECT_LE(m->divergence_interior_ratio, 1.0);
        EXPECT_LE(m->divergence_faces_ratio, 1.0);
        EXPECT_LE(m->seam_excess, b.defaults.seam_excess + 0.05);
        EXPECT_LE(m->step_prominence, b.defaults.step_prominence + 0.05);
    }
}

INSTANTIATE_TEST_SUITE_P(Stationary, Family, ::testing::ValuesIn(names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                             std::string n = info.param;
                             for (char& c : n)
                                 if (c == ' ') c = '_';
                             return n;
                         });
