#include "field.hpp"

#include <glm/vector_relational.hpp>

#include "loopfield/io/box_frame.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "loopfield/io/frame_files.hpp"

#include <cerrno>
#include <cmath>
#include <filesystem>
#include <optional>
#include <cstring>
#include <sstream>

namespace loopfield::python {

// The border modes by name, in enum order (core names Fill and Codec, not Border).
const std::pair<Border, const char*> border_names[] = {{Border::clamp, "clamp"}, {Border::zero, "zero"}};

Border parse_border(const std::string& name) {
    std::string known;
    for (const auto& [border, text] : border_names) {
        if (name == text) return border;
        known += (known.empty() ? "" : ", ") + std::string(text);
    }
    throw Error("border: '" + name + "' is not one of " + known);
}

const char* border_name(Border b) {
    for (const auto& [border, text] : border_names)
        if (border == b) return text;
    throw Error("border: unknown mode " + std::to_string(int(b)));
}

Param border_param() { return optional("border", "str", std::string(border_name(SamplerOptions{}.border))); }

std::unique_ptr<FrameSource> loop_source(const py::object& loop, const Grid& grid, double fps, FrameArray& keep) {
    if (py::isinstance<PyField>(loop)) return std::make_unique<FieldFrameSource>(loop.cast<PyField&>().ptr());
    keep = frame_array(loop, "loop", "K", grid.origin, grid.voxel_size);
    return std::make_unique<BorrowedSource>(borrowed_source(keep, fps));
}

namespace {

/// Frames of a field as Unity .vf or Unreal .fga files, one per frame: `directory/name.0000.vf` ...,
/// on the field's grid or resampled to `dims` (.fga holds at most 128 voxels an axis in Unreal).
std::vector<std::string> export_engine_frames(const Field& field, const std::string& format, const std::string& directory,
                                              const std::string& name, const std::optional<glm::ivec3>& dims) {
    if (format != "vf" && format != "fga")
        throw Error("export_frames: format '" + format + "' is not one of vf (Unity), fga (Unreal)");
    if (name.empty()) throw Error("export_frames: name is empty");
    if (dims && glm::any(glm::lessThan(*dims, glm::ivec3(1))))
        throw Error("export_frames: resample " + std::to_string(dims->x) + ", " + std::to_string(dims->y) + ", " +
                    std::to_string(dims->z) + " must be at least 1 on each axis");
    std::error_code ec;
    std::filesystem::create_directories(directory, ec);
    if (!std::filesystem::is_directory(directory)) throw Error(directory + ": cannot make the output directory");
    std::vector<std::string> paths;
    Frame frame(field.grid().voxel_count());
    for (int k = 0; k < field.frame_count(); ++k) {
        field.decode_frame(k, &frame[0].x, 0);
        const io::BoxFrame box = dims ? io::resample_trilinear(field.grid(), frame, *dims) : io::box_frame(field.grid(), frame);
        const std::string path = io::frame_file_name(directory + "/" + name + ".%04d." + format, k);
        if (format == "vf") io::write_vf(path, box.dims, box.frame);
        else io::write_fga(path, box);
        paths.push_back(path);
    }
    io::remove_frames_from(directory, name, format, field.frame_count());  // an earlier, longer export's
    return paths;
}

std::string repr_field(const PyField& f) {
    const Field& x = f.field();
    const Grid& g = x.grid();
    std::ostringstream s;
    s << "<loopfield.Field K=" << x.frame_count() << " fps=" << x.fps() << " dims=(" << g.dims.x << ", " << g.dims.y
      << ", " << g.dims.z << ") voxel_size=" << g.voxel_size << " codec=" << codec_name(x.codec())
      << " bytes=" << x.byte_size() << " ratio=" << x.compression_ratio() << "x border=" << border_name(f.border())
      << ">";
    return s.str();
}

}  // namespace

void bind_field(py::module_& m) {
    const Param border = border_param();
    const Signature sample_sig("Field.sample", {required("t", "float"), required("points", "numpy.typing.ArrayLike")},
                               {}, "numpy.ndarray");
    const Signature frame_sig("Field.frame",
                              {required("k", "int"), optional("dtype", "numpy.typing.DTypeLike",
                                                              numpy_attr("float32"), "numpy.float32")},
                              {}, "numpy.ndarray");
    const Signature save_sig("Field.save", {required("path", "str | os.PathLike")}, {}, "None");
    const Signature export_sig("Field.export_frames",
                               {required("format", "str"), required("directory", "str | os.PathLike")},
                               {optional("name", "str", std::string("loop")),
                                optional("resample", "tuple[int, int, int] | None", py::none())},
                               "list[str]");

    const Signature player_frame_sig("FramePlayer.frame",
                                     {required("k", "int"), optional("dtype", "numpy.typing.DTypeLike",
                                                                     numpy_attr("float32"), "numpy.float32")},
                                     {}, "numpy.ndarray");
    py::class_<PyFramePlayer, std::shared_ptr<PyFramePlayer>>(
        m, "FramePlayer",
        "Decodes a field's frames for one consumer that asks for them mostly in order (Field.player()): it "
        "keeps what the frames still to come are predicted from, so each frame in order decodes little more "
        "than itself. Any order gives Field.frame's values exactly, only slower. Calls from several threads "
        "take turns.")
        .def(
            "frame",
            [player_frame_sig](PyFramePlayer& p, const py::args& args, const py::kwargs& kwargs) {
                const Args a = player_frame_sig.bind(args, kwargs);
                return p.frame(a.i("k"), a["dtype"]);
            },
            player_frame_sig.doc("Decoded frame k (0 <= k < K) as (nz, ny, nx, 3), float32 or float16, as Field.frame.")
                .c_str())
        .def_property_readonly("kept_bytes", &PyFramePlayer::kept_bytes,
                               "Bytes the player holds for the frames to come (about log2(frames per group) "
                               "frames of float32 when playing forward: three for the default groups of 8).");

    py::class_<PyField, std::shared_ptr<PyField>>(m, "Field",
                        "A baked loop of K frames, compressed. Immutable; sample() may run from many threads at once.")
        .def_property_readonly("frame_count", [](const PyField& f) { return f.field().frame_count(); })
        .def("__len__", [](const PyField& f) { return f.field().frame_count(); })
        .def_property_readonly("fps", [](const PyField& f) { return f.field().fps(); })
        .def_property_readonly("dims",
                               [](const PyField& f) {
                                   const glm::ivec3 d = f.field().grid().dims;
                                   return py::make_tuple(d.x, d.y, d.z);
                               })
        .def_property_readonly("origin",
                               [](const PyField& f) {
                                   const glm::dvec3 o = f.field().grid().origin;
                                   return py::make_tuple(o.x, o.y, o.z);
                               })
        .def_property_readonly("voxel_size", [](const PyField& f) { return f.field().grid().voxel_size; })
        .def_property_readonly("bounds",
                               [](const PyField& f) {
                                   const glm::dvec3 a = f.field().bounds_min(), b = f.field().bounds_max();
                                   return py::make_tuple(py::make_tuple(a.x, a.y, a.z), py::make_tuple(b.x, b.y, b.z));
                               })
        .def_property_readonly("codec", [](const PyField& f) { return std::string(codec_name(f.field().codec())); })
        .def_property_readonly("tolerance", [](const PyField& f) { return f.field().tolerance(); })
        .def_property_readonly("max_speed", [](const PyField& f) { return f.field().max_speed(); })
        .def_property_readonly("max_rel_error", [](const PyField& f) { return f.field().max_rel_error(); })
        .def_property_readonly("rms_rel_error", [](const PyField& f) { return f.field().rms_rel_error(); })
        .def_property_readonly("byte_size", [](const PyField& f) { return f.field().byte_size(); })
        .def_property_readonly("compression_ratio", [](const PyField& f) { return f.field().compression_ratio(); })
        .def_property_readonly("border", [](const PyField& f) { return std::string(border_name(f.border())); })
        .def_property_readonly("provenance", [](const PyField& f) { return f.field().provenance_json(); })
        .def(
            "sample",
            [sample_sig](PyField& f, const py::args& args, const py::kwargs& kwargs) {
                const Args a = sample_sig.bind(args, kwargs);
                return f.sample(a.d("t"), a["points"]);
            },
            sample_sig
                .doc(std::string("Velocities at time t (frames, any real, taken mod K) of world points of shape (..., 3); "
                                 "the same shape out, float32. Points outside the grid follow the border mode.\n\n") +
                     dtype_rule)
                .c_str())
        .def(
            "frame",
            [frame_sig](PyField& f, const py::args& args, const py::kwargs& kwargs) {
                const Args a = frame_sig.bind(args, kwargs);
                return f.frame(a.i("k"), a["dtype"]);
            },
            frame_sig.doc("Decoded frame k (0 <= k < K) as (nz, ny, nx, 3), float32 or float16.").c_str())
        .def("frames", &PyField::frames, "frames() -> numpy.ndarray\n\nAll K decoded frames as (K, nz, ny, nx, 3) float32.")
        .def(
            "player", [](const PyField& f) { return std::make_shared<PyFramePlayer>(f); },
            "player() -> FramePlayer\n\nA FramePlayer of this field's frames, for playing them in order.")
        .def(
            "save",
            [save_sig](const PyField& f, const py::args& args, const py::kwargs& kwargs) {
                const Args a = save_sig.bind(args, kwargs);
                f.field().save(a.path("path"));
            },
            save_sig
                .doc("Writes the .lfld asset to a path (str or os.PathLike), through a temporary file renamed "
                     "when complete.")
                .c_str())
        .def(
            "export_frames",
            [export_sig](const PyField& f, const py::args& args, const py::kwargs& kwargs) {
                const Args a = export_sig.bind(args, kwargs);
                std::optional<glm::ivec3> dims;
                if (!a["resample"].is_none()) {
                    const glm::dvec3 d = a.point("resample");
                    for (int c = 0; c < 3; ++c)  // before converting: a NaN or a huge value has no int
                        if (!(std::fabs(d[c]) <= 65536.0) || d[c] != std::floor(d[c]))
                            throw Error("resample: expected 3 whole numbers of voxels up to 65536, got " +
                                        std::to_string(d[c]));
                    dims = glm::ivec3(int(d.x), int(d.y), int(d.z));
                }
                const std::string format = a.s("format"), directory = a.path("directory"), name = a.s("name");
                py::gil_scoped_release nogil;
                return export_engine_frames(f.field(), format, directory, name, dims);
            },
            export_sig
                .doc("Writes the K frames as engine vector fields, one file per frame: format 'vf' (Unity VFX "
                     "Graph) or 'fga' (Unreal), named directory/NAME.0000.vf ..., on the field's grid or resampled "
                     "to resample=(nx, ny, nz) voxels (Unreal reads at most 128 an axis). Returns the paths.")
                .c_str())
        .def(
            "to_bytes",
            [](const PyField& f) {
                return py::bytes(reinterpret_cast<const char*>(f.field().data()), f.field().byte_size());
            },
            "to_bytes() -> bytes\n\nThe .lfld asset's bytes, as save() writes them; open() reads them back.")
        .def("__repr__", &repr_field);

    const Signature open_sig("open", {required("source", "str | os.PathLike | bytes | bytearray | memoryview")},
                             {border}, "Field");
    m.def(
        "open",
        [open_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = open_sig.bind(args, kwargs);
            const Border b = parse_border(a.s("border"));
            const py::object source = a["source"];
            if (py::isinstance<py::bytes>(source) || py::isinstance<py::bytearray>(source) ||
                py::isinstance<py::memoryview>(source)) {
                const py::buffer_info info = py::buffer(source).request();
                const std::size_t size = std::size_t(info.size) * std::size_t(info.itemsize);
                return std::make_shared<PyField>(Field::from_memory(info.ptr, size, BufferMode::copy), b);
            }
            if (!is_path(source))
                throw py::type_error("source: expected a path (str or os.PathLike) or the asset's bytes, got " +
                                     describe_value(source));
            const std::string path = path_argument(source, "source");
            try {
                return std::make_shared<PyField>(Field::open(path), b);
            } catch (const FileError& e) {
                // As Python's open() raises: OSError(errno, strerror, path), so FileNotFoundError when missing.
                PyErr_SetObject(PyExc_OSError,
                                py::make_tuple(e.error_number(), std::strerror(e.error_number()), path).ptr());
                throw py::error_already_set();
            }
        },
        open_sig
            .doc("Opens an .lfld asset from a path (str or os.PathLike) or from its bytes (bytes, bytearray, "
                 "memoryview; copied). border: 'clamp' (points outside take the nearest voxel) or 'zero'.")
            .c_str());
}

}  // namespace loopfield::python
