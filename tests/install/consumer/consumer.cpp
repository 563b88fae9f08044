// Uses the installed C++ library and C ABI: bake a tiny loop, encode it, sample it both ways.
#include <cmath>
#include <cstdio>

#include <loopfield.h>
#include <loopfield/field.hpp>
#include <loopfield/pipeline.hpp>
#include <loopfield/version.hpp>
#include "loopfield/sampler.hpp"

int main() {
    using namespace loopfield;
    Sequence in;
    in.grid.dims = {4, 4, 4};
    for (int f = 0; f < 8; ++f) in.frames.emplace_back(in.grid.voxel_count(), glm::vec3(float(f), 0.0f, 1.0f));
    BakeOptions o;
    o.schedule.kind = ScheduleKind::simple;
    o.schedule.loop = 4;
    SequenceSource source(in);
    EncodeOptions e;
    e.codec = Codec::raw;
    const auto field = bake_field(source, BakePlan(in.grid, o), e);
    const glm::vec3 v = Sampler(field).sample(2.0, glm::dvec3(2.0));
    std::printf("loopfield %s: sample at t = 2 is (%g, %g, %g); C ABI %s\n", version_string(), v.x, v.y, v.z,
                lf_result_string(LF_OK));
    return v.x == 2.0f && v.z == 1.0f ? 0 : 1;
}
