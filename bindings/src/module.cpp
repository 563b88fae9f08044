// loopfield — the Python module: NumPy in and out, over the same bake pipeline as the C ABI.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <climits>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "loopfield/bake.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/io/input.hpp"
#include "loopfield/metrics.hpp"
#include "loopfield/pipeline.hpp"
#include "loopfield/version.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif
#include "source_pipeline.hpp"
#include "sources.hpp"

namespace py = pybind11;
using namespace loopfield;

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

std::string shape_string(const py::array& a) {
    std::ostringstream s;
    s << "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
    s << (a.ndim() == 1 ? ",)" : ")");
    return s.str();
}

/// Frames as (F, nz, ny, nx, 3) on a grid placed by origin and voxel size.
struct FrameArray {
    FloatArray array;
    Grid grid;
    int frames = 0;
};

// The `origin` keyword: three world coordinates.
glm::dvec3 origin_point(const std::vector<double>& origin) {
    if (origin.size() != 3) throw Error("origin: expected 3 values (x, y, z), got " + std::to_string(origin.size()));
    return {origin[0], origin[1], origin[2]};
}

FrameArray frame_array(const py::handle& frames, const std::string& what, const std::vector<double>& origin,
                       double voxel_size) {
    // The shape is checked on the array as given, before a conversion could copy a huge one.
    const py::array given = py::array::ensure(frames);
    if (!given) throw Error(what + ": expected a float32 array of shape (frames, nz, ny, nx, 3)");
    if (given.ndim() != 5 || given.shape(4) != 3)
        throw Error(what + ": expected shape (frames, nz, ny, nx, 3), got " + shape_string(given));
    const char* axis_names[4] = {"frames", "nz", "ny", "nx"};
    for (int i = 0; i < 4; ++i)
        if (given.shape(i) > INT_MAX)
            throw Error(what + ": axis " + std::to_string(i) + " (" + axis_names[i] + ") has " +
                        std::to_string(given.shape(i)) + " entries, more than " + std::to_string(INT_MAX));
    const glm::dvec3 corner = origin_point(origin);
    FrameArray f;
    f.array = FloatArray::ensure(given);
    if (!f.array) throw Error(what + ": expected a float32 array of shape (frames, nz, ny, nx, 3)");
    f.frames = int(f.array.shape(0));
    f.grid.dims = {int(f.array.shape(3)), int(f.array.shape(2)), int(f.array.shape(1))};
    f.grid.origin = corner;
    f.grid.voxel_size = voxel_size;
    return f;
}

bridge::BorrowedSource borrowed_source(const FrameArray& f, double fps) {
    return bridge::BorrowedSource(f.grid, fps, f.array.data(), std::size_t(f.array.size()), f.frames);
}

/// The flow line as float64 so that points given in double are not rounded to float.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

FlowLine flow_line_double(const py::object& flowline) {
    FlowLine line;
    if (flowline.is_none()) return line;
    DoubleArray a = DoubleArray::ensure(flowline);
    if (!a || a.ndim() != 2 || a.shape(1) != 3)
        throw Error("flowline: expected shape (points, 3), got " + (a ? shape_string(a) : std::string("a non-array")));
    for (py::ssize_t i = 0; i < a.shape(0); ++i) line.points.emplace_back(a.at(i, 0), a.at(i, 1), a.at(i, 2));
    return line;
}

// The loop options of bake() and bake_frames(), beyond the schedule's basic ones.
struct LoopOptions {
    std::string overlap, fill;
    int seam_blend;
    bool keep_variance, project;
    std::string phase, placement;
};

// loop: K, or (MIN, MAX) to search K in that range; start: a frame, or "auto" to search it.
BakeOptions bake_options(const py::object& loop, const std::string& schedule, const py::object& flowline, int blocks,
                         int block_size, const LoopOptions& l, const py::object& start, int blend,
                         const py::object& step, int threads) {
    BakeOptions o;
    o.schedule.kind = parse_schedule_kind(schedule);
    if (py::isinstance<py::tuple>(loop) || py::isinstance<py::list>(loop)) {
        const auto range = loop.cast<std::vector<int>>();
        if (range.size() != 2)
            throw Error("loop: a search range is (MIN, MAX), got " + std::to_string(range.size()) + " values");
        o.search.loop_min = range[0];
        o.search.loop_max = range[1];
        o.schedule.loop = range[0];
    } else {
        o.schedule.loop = loop.cast<int>();
    }
    if (py::isinstance<py::str>(start)) {
        const std::string text = start.cast<std::string>();
        if (text != "auto") throw Error("start: '" + text + "' is not a frame or 'auto'");
        o.search.start = true;
    } else {
        o.schedule.start = start.cast<int>();
    }
    o.phase = parse_phase(l.phase);
    o.placement = parse_placement(l.placement);
    o.schedule.blend = blend;
    o.schedule.step = step.is_none() ? ScheduleOptions::fit_step : step.cast<double>();
    o.schedule.seam_blend = l.seam_blend;
    o.overlap = parse_overlap(l.overlap);
    o.keep_variance = l.keep_variance;
    o.project = l.project;
    const std::string& fill = l.fill;
    if (py::isinstance<py::str>(flowline)) {
        if (flowline.cast<std::string>() != "auto") throw Error("flowline: a string must be 'auto'");
        o.auto_flowline = true;
    } else {
        o.flowline = flow_line_double(flowline);
    }
    o.blocks = blocks;
    o.block_size = block_size;
    o.fill = parse_fill(fill);
    o.threads = threads;
    return o;
}

EncodeOptions encode_options(const std::string& codec, double tolerance, int brick, int frames_per_group,
                             int threads, int zstd_level) {
    EncodeOptions e;
    e.codec = parse_codec(codec);
    e.tolerance = tolerance;
    e.brick = brick;
    e.frames_per_group = frames_per_group;
    e.threads = threads;
    e.zstd_level = zstd_level;
    e.validate();
    return e;
}

/// Progress with the GIL released: the callback takes it back; returning True (or raising)
/// cancels, and a raised exception is re-raised after the bake stops.
class PyProgress {
public:
    explicit PyProgress(py::object callback) : callback_(std::move(callback)) {}
    BakeControl control() {
        BakeControl c;
        c.cancel = &cancel_;
        c.progress = [this](int done, int total) {
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() != 0) {
                error_ = py::error_already_set();
                cancel_ = true;
                return;
            }
            if (callback_.is_none()) return;
            try {
                if (py::bool_(callback_(done, total))) cancel_ = true;
            } catch (py::error_already_set& e) {
                error_ = std::move(e);
                cancel_ = true;
            }
        };
        return c;
    }
    /// After the bake, with the GIL held: re-raises the callback's exception, or Cancelled.
    void rethrow() {
        if (error_) {
            py::error_already_set e = std::move(*error_);
            error_.reset();
            throw e;
        }
        if (cancel_) throw Cancelled("bake cancelled");
    }

private:
    py::object callback_;
    std::atomic<bool> cancel_{false};
    std::optional<py::error_already_set> error_;
};

/// A field and the samplers its calls lease (one per concurrently sampling thread).
class PyField {
public:
    PyField(std::shared_ptr<const Field> field, Border border)
        : field_(field), samplers_(std::move(field), [&] {
              SamplerOptions o;
              o.border = border;
              return o;
          }()) {}

    const Field& field() const { return *field_; }
    const std::shared_ptr<const Field>& ptr() const { return field_; }

    py::array_t<float> sample(double t, const py::handle& points_in) {
        FloatArray points = FloatArray::ensure(points_in);
        if (!points || points.ndim() < 1 || points.shape(points.ndim() - 1) != 3)
            throw Error("points: expected shape (..., 3), got " +
                        (points ? shape_string(points) : std::string("a non-array")));
        std::vector<py::ssize_t> shape(points.shape(), points.shape() + points.ndim());
        py::array_t<float> out(shape);
        const std::size_t count = std::size_t(points.size() / 3);
        const float* xyz = points.data();
        float* o = out.mutable_data();
        {
            py::gil_scoped_release nogil;
            SamplerPool::Lease sampler(samplers_);
            sampler->sample_batch(t, xyz, count, o);
        }
        return out;
    }

    py::array frame(int k, const py::object& dtype) {
        const Grid& g = field_->grid();
        if (k < 0 || k >= field_->frame_count())
            throw py::index_error("frame " + std::to_string(k) + " is outside [0, " +
                                  std::to_string(field_->frame_count()) + ")");
        const std::vector<py::ssize_t> shape{g.dims.z, g.dims.y, g.dims.x, 3};
        const py::dtype dt = py::dtype::from_args(dtype);
        if (dt.equal(py::dtype::of<float>())) {
            py::array_t<float> out(shape);
            float* o = out.mutable_data();
            py::gil_scoped_release nogil;
            field_->decode_frame(k, o, 0);
            return std::move(out);
        }
        const py::dtype half = py::dtype::from_args(py::str("float16"));
        if (dt.equal(half)) {
            // Explicit strides: pybind11 < 2.12 misreads dtype.itemsize under NumPy 2.
            const py::ssize_t h = sizeof(std::uint16_t);
            const std::vector<py::ssize_t> strides{3 * g.dims.x * g.dims.y * h, 3 * g.dims.x * h, 3 * h, h};
            py::array out(half, shape, strides);
            auto* o = static_cast<std::uint16_t*>(out.mutable_data());
            py::gil_scoped_release nogil;
            field_->decode_frame_half(k, o, 0);
            return out;
        }
        throw Error("frame: dtype must be float32 or float16, got " + py::str(static_cast<const py::handle&>(dt)).cast<std::string>());
    }

    py::array_t<float> frames() {
        const Grid& g = field_->grid();
        const int K = field_->frame_count();
        py::array_t<float> out(std::vector<py::ssize_t>{K, g.dims.z, g.dims.y, g.dims.x, 3});
        float* o = out.mutable_data();
        py::gil_scoped_release nogil;
        for (int k = 0; k < K; ++k) field_->decode_frame(k, o + std::size_t(k) * 3 * g.voxel_count(), 0);
        return out;
    }

    Border border() const { return samplers_.options().border; }

private:
    std::shared_ptr<const Field> field_;
    SamplerPool samplers_;
};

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

std::string repr_metrics(const LoopMetrics& m) {
    std::ostringstream s;
    s << "<loopfield.Metrics seam_ratio=" << m.seam_ratio << " worst_step=" << m.worst_step
      << " voxel_peak_ratio=" << m.voxel_peak_ratio << " energy_retention=" << m.energy_retention
      << " fluctuation_retention=" << m.fluctuation_retention << " divergence_ratio=" << m.divergence_ratio
      << " seam_excess=" << m.seam_excess << " step_prominence=" << m.step_prominence << " detail=" << m.detail
      << " high_k=" << m.high_k << ">";
    return s.str();
}

/// A loop for metrics: a Field (its decoded frames) or an array of frames on the input's grid.
std::unique_ptr<FrameSource> loop_source(const py::object& loop, const Grid& grid, double fps, FrameArray& keep) {
    if (py::isinstance<PyField>(loop)) return std::make_unique<FieldFrameSource>(loop.cast<PyField&>().ptr());
    keep = frame_array(loop, "loop", {grid.origin.x, grid.origin.y, grid.origin.z}, grid.voxel_size);
    return std::make_unique<bridge::BorrowedSource>(borrowed_source(keep, fps));
}

}  // namespace

PYBIND11_MODULE(_loopfield, m) {
    m.doc() = "loopfield: seamlessly looping 3D velocity fields (the staggered flow-line method), compressed, sampled";
    m.attr("__version__") = version_string();

    // Keyword defaults are the core's own, so the module and the C ABI bake the same bytes.
    const BakeOptions bd;
    const ScheduleOptions& sd = bd.schedule;
    const EncodeOptions ed;
    const Grid gd;
    const Sequence qd;
    const SamplerOptions samd;
    const std::string overlap_default = to_string(bd.overlap);
    const std::string phase_default = to_string(bd.phase), placement_default = to_string(bd.placement);
    const std::string schedule_default = to_string(sd.kind), fill_default = to_string(bd.fill),
                      codec_default = codec_name(ed.codec), border_default = border_name(samd.border);
    const std::vector<double> origin_default{gd.origin.x, gd.origin.y, gd.origin.z};

    // Cancelled is registered last, so it is tried before its base Error.
    const py::exception<Error>& error = py::register_exception<Error>(m, "Error", PyExc_ValueError);
    py::register_exception<Cancelled>(m, "Cancelled", error.ptr());

    py::class_<LoopMetrics>(m, "Metrics",
                            "How smooth a loop is, what it kept, and its own artefacts apart from the input's drift "
                            "(DESIGN.md \"Measuring a loop\").")
        .def_readonly("seam_ratio", &LoopMetrics::seam_ratio)
        .def_readonly("worst_step", &LoopMetrics::worst_step)
        .def_readonly("voxel_peak_ratio", &LoopMetrics::voxel_peak_ratio)
        .def_readonly("energy_retention", &LoopMetrics::energy_retention)
        .def_readonly("fluctuation_retention", &LoopMetrics::fluctuation_retention)
        .def_readonly("fluctuation_retention_worst", &LoopMetrics::fluctuation_retention_worst)
        .def_readonly("divergence_ratio", &LoopMetrics::divergence_ratio)
        .def_readonly("input_step_rms_median", &LoopMetrics::input_step_rms_median)
        .def_readonly("seam_excess", &LoopMetrics::seam_excess)
        .def_readonly("step_prominence", &LoopMetrics::step_prominence)
        .def_readonly("detail", &LoopMetrics::detail)
        .def_readonly("high_k", &LoopMetrics::high_k)
        .def_readonly("input_step_rms_max", &LoopMetrics::input_step_rms_max)
        .def("as_dict",
             [](const LoopMetrics& x) {
                 py::dict d;
                 d["seam_ratio"] = x.seam_ratio;
                 d["worst_step"] = x.worst_step;
                 d["voxel_peak_ratio"] = x.voxel_peak_ratio;
                 d["energy_retention"] = x.energy_retention;
                 d["fluctuation_retention"] = x.fluctuation_retention;
                 d["fluctuation_retention_worst"] = x.fluctuation_retention_worst;
                 d["divergence_ratio"] = x.divergence_ratio;
                 d["input_step_rms_median"] = x.input_step_rms_median;
                 d["seam_excess"] = x.seam_excess;
                 d["step_prominence"] = x.step_prominence;
                 d["detail"] = x.detail;
                 d["high_k"] = x.high_k;
                 d["input_step_rms_max"] = x.input_step_rms_max;
                 return d;
             })
        .def("__repr__", &repr_metrics);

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
        .def("sample", &PyField::sample, py::arg("t"), py::arg("points"),
             "Velocities at time t (frames, any real, mod K) of world points of shape (..., 3); same shape out.")
        .def("frame", &PyField::frame, py::arg("k"), py::arg("dtype") = py::dtype::of<float>(),
             "Decoded frame k as (nz, ny, nx, 3), float32 or float16.")
        .def("frames", &PyField::frames, "All K decoded frames as (K, nz, ny, nx, 3) float32.")
        .def(
            "save",
            [](const PyField& f, const py::object& path) {
                f.field().save(py::str(py::module_::import("os").attr("fspath")(path)));
            },
            py::arg("path"), "Writes the .lfld asset to a path (str or os.PathLike), through a temporary file renamed "
                             "when complete.")
        .def("to_bytes",
             [](const PyField& f) {
                 return py::bytes(reinterpret_cast<const char*>(f.field().data()), f.field().byte_size());
             })
        .def("__repr__", &repr_field);

    m.def(
        "bake",
        [](const py::handle& frames, const py::object& loop, const std::string& schedule, const py::object& flowline,
           int blocks, int block_size, const std::string& overlap, const std::string& fill, int seam_blend,
           bool keep_variance, bool project, const std::string& phase, const std::string& placement,
           const py::object& start, int blend, const py::object& step, int threads,
           const std::vector<double>& origin, double voxel_size, double fps, const std::string& codec,
           double tolerance, int brick, int frames_per_group, int zstd_level, const py::object& progress,
           const std::string& border) {
            const FrameArray f = frame_array(frames, "frames", origin, voxel_size);
            bridge::BorrowedSource source = borrowed_source(f, fps);
            const BakePlan plan = plan_bake(
                source, bake_options(loop, schedule, flowline, blocks, block_size,
                                     {overlap, fill, seam_blend, keep_variance, project, phase, placement}, start, blend,
                                     step, threads));
            const EncodeOptions e = encode_options(codec, tolerance, brick, frames_per_group, threads, zstd_level);
            const Border b = parse_border(border);
            PyProgress p(progress);
            std::shared_ptr<const Field> field;
            {
                py::gil_scoped_release nogil;
                try {
                    field = bake_field(source, plan, e, p.control());
                } catch (const Cancelled&) {
                }
            }
            p.rethrow();
            return std::make_shared<PyField>(std::move(field), b);
        },
        py::arg("frames"), py::kw_only(), py::arg("loop") = sd.loop, py::arg("schedule") = schedule_default,
        py::arg("flowline") = py::none(), py::arg("blocks") = bd.blocks, py::arg("block_size") = bd.block_size,
        py::arg("overlap") = overlap_default, py::arg("fill") = fill_default, py::arg("seam_blend") = sd.seam_blend,
        py::arg("keep_variance") = bd.keep_variance, py::arg("project") = bd.project,
        py::arg("phase") = phase_default, py::arg("placement") = placement_default, py::arg("start") = sd.start,
        py::arg("blend") = sd.blend, py::arg("step") = py::none(),
        py::arg("threads") = bd.threads, py::arg("origin") = origin_default, py::arg("voxel_size") = gd.voxel_size,
        py::arg("fps") = qd.fps, py::arg("codec") = codec_default, py::arg("tolerance") = ed.tolerance, py::arg("brick") = ed.brick,
        py::arg("frames_per_group") = ed.frames_per_group, py::arg("zstd_level") = ed.zstd_level, py::arg("progress") = py::none(),
        py::arg("border") = border_default,
        "Bakes a seamless loop of `loop` frames from frames (F, nz, ny, nx, 3) and compresses it into a Field. "
        "progress(done, total) is called after each output frame; returning True cancels the bake (it then "
        "raises loopfield.Cancelled), and an exception it raises stops the bake and is raised again.");

    m.def(
        "bake_frames",
        [](const py::handle& frames, const py::object& loop, const std::string& schedule, const py::object& flowline,
           int blocks, int block_size, const std::string& overlap, const std::string& fill, int seam_blend,
           bool keep_variance, bool project, const std::string& phase, const std::string& placement,
           const py::object& start, int blend, const py::object& step, int threads,
           const std::vector<double>& origin, double voxel_size, double fps, const py::object& progress) {
            const FrameArray f = frame_array(frames, "frames", origin, voxel_size);
            bridge::BorrowedSource source = borrowed_source(f, fps);
            const BakePlan plan = plan_bake(
                source, bake_options(loop, schedule, flowline, blocks, block_size,
                                     {overlap, fill, seam_blend, keep_variance, project, phase, placement}, start, blend,
                                     step, threads));
            const std::size_t floats = 3 * f.grid.voxel_count();
            py::array_t<float> out(std::vector<py::ssize_t>{plan.loop(), f.array.shape(1), f.array.shape(2),
                                                            f.array.shape(3), 3});
            float* o = out.mutable_data();
            PyProgress p(progress);
            {
                py::gil_scoped_release nogil;
                try {
                    bake(source, plan,
                         [&](int t, const Frame& frame) {
                             std::memcpy(o + std::size_t(t) * floats, frame.data(), floats * sizeof(float));
                         },
                         p.control());
                } catch (const Cancelled&) {
                }
            }
            p.rethrow();
            return out;
        },
        py::arg("frames"), py::kw_only(), py::arg("loop") = sd.loop, py::arg("schedule") = schedule_default,
        py::arg("flowline") = py::none(), py::arg("blocks") = bd.blocks, py::arg("block_size") = bd.block_size,
        py::arg("overlap") = overlap_default, py::arg("fill") = fill_default, py::arg("seam_blend") = sd.seam_blend,
        py::arg("keep_variance") = bd.keep_variance, py::arg("project") = bd.project,
        py::arg("phase") = phase_default, py::arg("placement") = placement_default, py::arg("start") = sd.start,
        py::arg("blend") = sd.blend, py::arg("step") = py::none(),
        py::arg("threads") = bd.threads, py::arg("origin") = origin_default, py::arg("voxel_size") = gd.voxel_size,
        py::arg("fps") = qd.fps, py::arg("progress") = py::none(),
        "Bakes the loop into K dense frames, an array (K, nz, ny, nx, 3) float32 (no compression).");

    m.def(
        "encode",
        [](const py::handle& frames, const std::vector<double>& origin, double voxel_size, double fps,
           const std::string& codec, double tolerance, int brick, int frames_per_group, int threads, int zstd_level,
           const std::string& border) {
            const FrameArray f = frame_array(frames, "frames", origin, voxel_size);
            bridge::BorrowedSource source = borrowed_source(f, fps);
            const EncodeOptions e = encode_options(codec, tolerance, brick, frames_per_group, threads, zstd_level);
            const Border b = parse_border(border);
            std::shared_ptr<const Field> field;
            {
                py::gil_scoped_release nogil;
                field = bridge::encode_source(source, e);
            }
            return std::make_shared<PyField>(std::move(field), b);
        },
        py::arg("frames"), py::kw_only(), py::arg("origin") = origin_default, py::arg("voxel_size") = gd.voxel_size,
        py::arg("fps") = qd.fps, py::arg("codec") = codec_default, py::arg("tolerance") = ed.tolerance,
        py::arg("brick") = ed.brick, py::arg("frames_per_group") = ed.frames_per_group, py::arg("threads") = ed.threads,
        py::arg("zstd_level") = ed.zstd_level, py::arg("border") = border_default, "Compresses frames (K, nz, ny, nx, 3) that already loop into a Field.");

#ifdef LOOPFIELD_HAVE_OPENVDB
    io::add_vdb_input();
#endif
    m.def(
        "load_frames",
        [](const py::object& path, const std::optional<std::string>& format, const std::vector<double>& origin,
           double voxel_size, const std::optional<double>& fps, int tiles_x, int slices, const std::string& grid,
           bool fill_gaps, const std::string& domain) {
            io::InputOptions o;
            if (format) o.format = *format;
            o.placement.origin = origin_point(origin);
            o.placement.voxel_size = voxel_size;
            o.fps_given = fps.has_value();
            if (fps) o.fps = *fps;
            o.exr_tiles_x = tiles_x;
            o.exr_slices = slices;
            o.vdb_grid = grid;
            o.vdb_fill_gaps = fill_gaps;
            o.vdb_domain = domain;
            const std::string file = py::str(py::module_::import("os").attr("fspath")(path));
            Sequence s;
            std::string report;
            {
                py::gil_scoped_release nogil;
                s = io::load_input(file, o, &report);
            }
            if (!report.empty()) py::module_::import("logging").attr("getLogger")("loopfield").attr("info")(report);
            const glm::ivec3 d = s.grid.dims;
            py::array_t<float> frames(std::vector<py::ssize_t>{s.frame_count(), d.z, d.y, d.x, 3});
            const std::size_t floats = 3 * s.grid.voxel_count();
            for (int f = 0; f < s.frame_count(); ++f)
                std::memcpy(frames.mutable_data() + std::size_t(f) * floats, s.frames[std::size_t(f)].data(),
                            floats * sizeof(float));
            py::dict placement;
            placement["origin"] = py::make_tuple(s.grid.origin.x, s.grid.origin.y, s.grid.origin.z);
            placement["voxel_size"] = s.grid.voxel_size;
            placement["fps"] = s.fps;
            return py::make_tuple(frames, placement);
        },
        py::arg("path"), py::kw_only(), py::arg("format") = py::none(), py::arg("origin") = origin_default,
        py::arg("voxel_size") = gd.voxel_size, py::arg("fps") = py::none(), py::arg("tiles_x") = 0,
        py::arg("slices") = 0, py::arg("grid") = "", py::arg("fill_gaps") = false, py::arg("domain") = "auto",
        "Reads input frames from any supported file: .npy, EXR atlases, .vf, .fga (one file, a pattern or a "
        "directory) and VDB caches when built. Returns (frames (F, nz, ny, nx, 3) float32, grid), grid "
        "a dict of origin, voxel_size and fps that bake(frames, **grid) takes. What a VDB reader chose is "
        "logged to the 'loopfield' logger.");

    m.def(
        "open",
        [](const py::object& source, const std::string& border) {
            const Border b = parse_border(border);
            if (py::isinstance<py::bytes>(source) || py::isinstance<py::bytearray>(source) ||
                py::isinstance<py::memoryview>(source)) {
                const py::buffer_info info = py::buffer(source).request();
                const std::size_t size = std::size_t(info.size) * std::size_t(info.itemsize);
                return std::make_shared<PyField>(Field::from_memory(info.ptr, size, BufferMode::copy), b);
            }
            const py::object path = py::module_::import("os").attr("fspath")(source);
            try {
                return std::make_shared<PyField>(Field::open(py::str(path)), b);
            } catch (const FileError& e) {
                // As Python's open() raises: OSError(errno, strerror, path), so FileNotFoundError when missing.
                PyErr_SetObject(PyExc_OSError,
                                py::make_tuple(e.error_number(), std::strerror(e.error_number()), path).ptr());
                throw py::error_already_set();
            }
        },
        py::arg("source"), py::kw_only(), py::arg("border") = border_default,
        "Opens an .lfld asset from a path (str or os.PathLike) or from its bytes.");

    m.def(
        "metrics",
        [gd, qd](const py::object& loop, const py::handle& input, const std::optional<std::vector<double>>& origin,
                 const std::optional<double>& voxel_size, int start, int count, bool periodic) {
            Grid place = gd;  // where the input lies: the field's grid, else the caller's placement
            if (origin) place.origin = origin_point(*origin);
            if (voxel_size) place.voxel_size = *voxel_size;
            if (py::isinstance<PyField>(loop)) {  // measure a field against input on the field's grid
                const Grid& g = loop.cast<PyField&>().field().grid();
                if (origin && place.origin != g.origin)
                    throw Error("metrics: origin differs from the field's (" + describe(g) +
                                "); leave origin out to measure on the field's grid");
                if (voxel_size && place.voxel_size != g.voxel_size)
                    throw Error("metrics: voxel_size " + std::to_string(*voxel_size) + " differs from the field's (" +
                                describe(g) + "); leave voxel_size out to measure on the field's grid");
                place = g;
            }
            const FrameArray in =
                frame_array(input, "input", {place.origin.x, place.origin.y, place.origin.z}, place.voxel_size);
            const double fps = qd.fps;  // metrics do not depend on the rate
            bridge::BorrowedSource input_source = borrowed_source(in, fps);
            FrameArray keep;
            std::unique_ptr<FrameSource> loop_frames = loop_source(loop, in.grid, fps, keep);
            py::gil_scoped_release nogil;
            return bridge::measure_sources(*loop_frames, input_source, start, count, periodic);
        },
        py::arg("loop"), py::arg("input"), py::kw_only(), py::arg("origin") = py::none(),
        py::arg("voxel_size") = py::none(), py::arg("start") = sd.start, py::arg("count") = 0, py::arg("periodic") = true,
        "Measures a loop (a Field or frames (K, nz, ny, nx, 3)) against input frames [start, start + count). "
        "A Field is measured on its own grid (origin and voxel_size, if given, must match it).");
}
