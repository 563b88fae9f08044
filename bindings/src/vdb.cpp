// loopfield Python module — what a VDB cache holds: its grids, and a scalar grid's frames.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>

#include "arguments.hpp"
#include "loopfield/io/input.hpp"
#include "loopfield/io/vdb.hpp"

namespace loopfield::python {

void bind_vdb(py::module_& m) {
    const Signature grids_sig("list_vdb_grids", {required("path", "str | os.PathLike")}, {}, "list[dict]");
    m.def(
        "list_vdb_grids",
        [grids_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = grids_sig.bind(args, kwargs);
            const std::string path = a.path("path");
            std::vector<io::VdbGridInfo> grids;
            {
                py::gil_scoped_release nogil;
                grids = io::list_vdb_grids(path);
            }
            py::list out;
            for (const io::VdbGridInfo& g : grids) {
                py::dict d;
                d["name"] = g.name;
                d["value_type"] = g.value_type;
                d["grid_class"] = g.grid_class;
                d["active_voxels"] = g.active_voxels;
                out.append(d);
            }
            return out;
        },
        grids_sig
            .doc("The grids of one .vdb file, in file order: dicts of name, value_type ('vec3s', 'float', ...), "
                 "grid_class ('staggered', 'fog volume', ...) and active_voxels. Reads the metadata only.")
            .c_str());

    const Signature channel_sig("load_channel", {required("path", "str | os.PathLike"), required("name", "str")},
                                {optional("grid", "str", std::string()), optional("fill_gaps", "bool", false),
                                 optional("domain", "str", std::string("auto"))},
                                "numpy.ndarray");
    m.def(
        "load_channel",
        [channel_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = channel_sig.bind(args, kwargs);
            io::InputOptions o;
            o.format = "vdb";
            o.vdb_grid = a.s("grid");
            o.vdb_fill_gaps = a.b("fill_gaps");
            o.vdb_domain = a.s("domain");
            const std::string path = a.path("path"), name = a.s("name");
            std::vector<std::shared_ptr<const ScalarFrame>> frames;
            Grid grid;
            {
                py::gil_scoped_release nogil;
                const io::OpenedInput in = io::open_input(path, o);
                const auto channels = io::open_channels(in, path, {name});
                grid = channels[0]->grid();
                for (int f = 0; f < channels[0]->frame_count(); ++f) frames.push_back(channels[0]->load(f));
            }
            const glm::ivec3 d = grid.dims;
            py::array_t<float> out(std::vector<py::ssize_t>{py::ssize_t(frames.size()), d.z, d.y, d.x});
            for (std::size_t f = 0; f < frames.size(); ++f)
                std::memcpy(out.mutable_data() + f * grid.voxel_count(), frames[f]->data(), grid.voxel_count() * sizeof(float));
            return out;
        },
        channel_sig
            .doc("A scalar grid (density, temperature, flame) of a VDB cache, every frame, as (F, nz, ny, nx) float32 on "
                 "the grid load_frames() gives the velocity of the same cache (the velocity's domain, the same gaps "
                 "filled). Raises loopfield.Error naming the file when a frame lacks the grid, listing its grids.")
            .c_str());
}

}  // namespace loopfield::python
