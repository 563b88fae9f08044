#include "loopfield/io/input.hpp"
#include "loopfield/io/vdb.hpp"

namespace loopfield::io {

void add_vdb_input() {
    add_input_format("vdb", [](const std::string& path, const InputOptions& o) {
        VdbReadOptions vdb;
        vdb.grid = o.vdb_grid;
        vdb.fill_gaps = o.vdb_fill_gaps;
        parse_vdb_domain(o.vdb_domain, vdb);
        vdb.velocity_unit = parse_vdb_velocity_unit(o.vdb_velocity_unit);
        vdb.mantaflow_time_scale = o.vdb_mantaflow_time_scale;
        if (o.fps_given) vdb.fps = o.fps;
        auto source = std::make_unique<VdbFrameSource>(path, vdb);
        std::string report = source->report().describe() + "\nvdb: " + describe(source->grid());
        const VdbFrameSource* velocity = source.get();
        auto open_channel = [velocity](const std::string& name) { return velocity->scalar_channel(name); };
        return OpenedInput{std::move(source), std::move(report), std::move(open_channel)};
    });
}

}  // namespace loopfield::io
