// The flame's default emitter, from the bake's flow line.
#include <algorithm>

#include "loopfield/choose.hpp"
#include "loopfield/flame.hpp"
#include "loopfield/provenance.hpp"

namespace loopfield {

FlameEmitter default_flame_emitter(FrameSource& loop, const std::string& provenance_json) {
    glm::dvec3 start;
    int block_size = 0;
    Provenance p;
    if (!provenance_json.empty()) p = parse_provenance(provenance_json, "the asset's provenance");
    if (p.staggered() && p.block_size > 0) {
        start = p.flowline.points.front();
        block_size = p.block_size;
    } else {
        const AutoFlowLine line = pick_flowline(loop, 0, loop.frame_count(), 1);
        start = line.line.points.front();
        block_size = line.block_size;
    }
    FlameEmitter e;
    e.centre = start;
    e.radius = 0.5 * std::max(block_size, 2) * loop.grid().voxel_size;
    return e;
}

}  // namespace loopfield
