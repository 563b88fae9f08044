// loopfield Python module — loopfield.Metrics, metrics() and flame().
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "arguments.hpp"
#include "field.hpp"
#include "loopfield/flame.hpp"
#include "loopfield/metrics.hpp"
#include "loopfield/schedule.hpp"

namespace loopfield::python {

namespace {

std::string repr_metrics(const LoopMetrics& m) {
    std::ostringstream s;
    s << "<loopfield.Metrics";
    for_each_metric(m, [&](const char* name, auto value, const char*) { s << " " << name << "=" << value; });
    s << ">";
    return s.str();
}

}  // namespace

void bind_metrics(py::module_& m) {
    const ScheduleOptions sd;
    const Grid gd;
    const Sequence qd;
    py::class_<LoopMetrics> metrics_class(
        m, "Metrics",
        "How smooth a loop is, what it kept, and its own artefacts apart from the input's drift "
        "(DESIGN.md \"Measuring a loop\"). Read-only attributes; as_dict() gives them all.");
#define LOOPFIELD_BIND_METRIC(type, name, what) metrics_class.def_readonly(#name, &LoopMetrics::name, what);
    LOOPFIELD_LOOP_METRICS(LOOPFIELD_BIND_METRIC)
#undef LOOPFIELD_BIND_METRIC
    metrics_class
        .def(
            "as_dict",
            [](const LoopMetrics& x) {
                py::dict d;
                for_each_metric(x, [&](const char* name, auto value, const char*) { d[name] = value; });
                return d;
            },
            "as_dict() -> dict\n\nEvery metric by name.")
        .def("__repr__", &repr_metrics);

    const Signature metrics_sig(
        "metrics", {required("loop", "Field | numpy.typing.ArrayLike"), required("input", "numpy.typing.ArrayLike")},
        {optional("origin", "tuple[float, float, float] | None", py::none()),
         optional("voxel_size", "float | None", py::none()), optional("start", "int", sd.start),
         optional("count", "int", 0), optional("periodic", "bool", true)},
        "Metrics");
    m.def(
        "metrics",
        [metrics_sig, gd, qd](const py::args& args, const py::kwargs& kwargs) {
            const Args a = metrics_sig.bind(args, kwargs);
            const py::object loop = a["loop"];
            const std::optional<glm::dvec3> origin =
                a["origin"].is_none() ? std::nullopt : std::optional<glm::dvec3>(a.point("origin"));
            const std::optional<double> voxel_size = a.optional_d("voxel_size");
            const int start = a.i("start"), count = a.i("count");
            const bool periodic = a.b("periodic");
            Grid place = gd;  // where the input lies: the field's grid, else the caller's placement
            if (origin) place.origin = *origin;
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
            const FrameArray in = frame_array(a["input"], "input", "F", place.origin, place.voxel_size);
            const double fps = qd.fps;  // metrics do not depend on the rate
            BorrowedSource input_source = borrowed_source(in, fps);
            FrameArray keep;
            std::unique_ptr<FrameSource> loop_frames = loop_source(loop, in.grid, fps, keep);
            py::gil_scoped_release nogil;
            return measure_loop_from(*loop_frames, input_source, start, count, periodic);
        },
        metrics_sig
            .doc(std::string("Measures a loop (a Field or frames (K, nz, ny, nx, 3), K >= 2) against input frames "
                             "[start, start + count) (count 0: all from start). A Field is measured on its own grid "
                             "(origin and voxel_size, if given, must match it).\n\n") +
                 dtype_rule)
            .c_str());

    const FlameOptions fo;
    const Signature flame_sig(
        "flame", {required("loop", "Field | numpy.typing.ArrayLike")},
        {optional("input", "numpy.typing.ArrayLike | None", py::none()),
         optional("origin", "tuple[float, float, float] | None", py::none()),
         optional("voxel_size", "float | None", py::none()), optional("fps", "float | None", py::none()),
         optional("start", "int", 0), optional("periods", "int", 3),
         optional("emitter", "tuple[float, float, float] | None", py::none()), optional("emitter_radius", "float", 0.0),
         optional("emitter_height", "float", 0.0), optional("cooling", "float", fo.cooling),
         optional("smoke_fade", "float", fo.smoke_fade), optional("exposure", "float", fo.exposure),
         optional("smoke_opacity", "float", fo.smoke_opacity), optional("axis", "str", std::string("y")),
         optional("min_height", "int", fo.min_height), optional("threads", "int", 0)},
        "dict");
    m.def(
        "flame",
        [flame_sig, gd, qd](const py::args& args, const py::kwargs& kwargs) {
            const Args a = flame_sig.bind(args, kwargs);
            const py::object loop = a["loop"];
            Grid place = gd;
            if (!a["origin"].is_none()) place.origin = a.point("origin");
            if (const auto h = a.optional_d("voxel_size")) place.voxel_size = *h;
            double fps = a.optional_d("fps").value_or(qd.fps);
            std::string provenance;
            if (py::isinstance<PyField>(loop)) {
                const Field& f = loop.cast<PyField&>().field();
                if (!a["origin"].is_none() || !a["voxel_size"].is_none() || !a["fps"].is_none())
                    throw Error("flame: a Field carries its grid and frame rate; leave origin, voxel_size and fps out");
                place = f.grid();
                fps = f.fps();
                provenance = f.provenance_json();
            }
            FrameArray keep;
            std::unique_ptr<FrameSource> loop_frames = loop_source(loop, place, fps, keep);
            std::optional<FrameArray> in;
            std::optional<BorrowedSource> input_source;
            if (!a["input"].is_none()) {
                in = frame_array(a["input"], "input", "F", loop_frames->grid().origin, loop_frames->grid().voxel_size);
                if (in->grid.dims != loop_frames->grid().dims)
                    throw Error("flame: input frames on " + describe(in->grid) + ", the loop on " +
                                describe(loop_frames->grid()));
                input_source.emplace(borrowed_source(*in, loop_frames->fps()));
            }
            const std::string axis = a.s("axis");
            if (axis != "x" && axis != "y" && axis != "z") throw Error("flame: axis is '" + axis + "', must be x, y or z");
            FlameOptions o;
            o.cooling = a.d("cooling");
            o.smoke_fade = a.d("smoke_fade");
            o.exposure = a.d("exposure");
            o.smoke_opacity = a.d("smoke_opacity");
            o.axis = axis[0] - 'x';
            o.min_height = a.i("min_height");
            o.threads = a.i("threads");
            const int periods = a.i("periods"), start = a.i("start");
            if (periods < 1) throw Error("flame: periods is " + std::to_string(periods) + ", must be at least 1");
            const bool emitter_given = !a["emitter"].is_none();
            const glm::dvec3 centre = emitter_given ? a.point("emitter") : glm::dvec3(0.0);
            const double radius = a.d("emitter_radius"), height = a.d("emitter_height");
            if (!(radius >= 0.0) || !std::isfinite(radius))
                throw Error("flame: emitter_radius is " + std::to_string(radius) + ", must be > 0 (0: half a block side)");
            const int K = loop_frames->frame_count();
            // Frames as (T, H, W, 3) uint8 RGB, as notebooks show them.
            struct Film {
                std::vector<std::uint8_t> bytes;
                int frames = 0, width = 0, height = 0;
            };
            auto keep_frame = [](Film& film) {
                return [&film](int, const FlameImage& image) {
                    film.width = image.width;
                    film.height = image.height;
                    ++film.frames;
                    for (float v : image.rgb)
                        film.bytes.push_back(std::uint8_t(std::lround(255.0f * std::clamp(v, 0.0f, 1.0f))));
                };
            };
            Film looped, driven;
            FlameMetrics loop_metrics, input_metrics;
            {
                py::gil_scoped_release nogil;
                if (!emitter_given || !(radius > 0.0)) {
                    const FlameEmitter e = default_flame_emitter(*loop_frames, provenance);
                    o.emitter.centre = emitter_given ? centre : e.centre;
                    o.emitter.radius = radius > 0.0 ? radius : e.radius;
                } else {
                    o.emitter.centre = centre;
                    o.emitter.radius = radius;
                }
                o.emitter.height = height;
                o.substeps = flame_substeps(*loop_frames, o);
                const FlameRecord lr = record_flame(*loop_frames, true, o, {K, periods * K}, K, keep_frame(looped));
                if (input_source) {
                    if (start < 0 || start >= input_source->frame_count())
                        throw Error("flame: start is " + std::to_string(start) + "; the input has " +
                                    std::to_string(input_source->frame_count()) + " frames");
                    FrameRange played(*input_source, start, input_source->frame_count() - start);
                    if (played.frame_count() < K + 3)
                        throw Error("flame: the input has " + std::to_string(played.frame_count()) + " frames from " +
                                    std::to_string(start) + "; its flame warms up for K = " + std::to_string(K) +
                                    " and needs 3 more");
                    const FlameRecord ir = record_flame(played, false, o, {K, played.frame_count() - K}, K, keep_frame(driven));
                    loop_metrics = measure_flame(lr, ir);
                    input_metrics = measure_flame(ir, ir);
                } else {
                    loop_metrics = measure_flame(lr, lr);
                }
            }
            auto as_array = [](const Film& f) {
                py::array_t<std::uint8_t> out(std::vector<py::ssize_t>{f.frames, f.height, f.width, 3});
                std::memcpy(out.mutable_data(), f.bytes.data(), f.bytes.size());
                return out;
            };
            auto as_dict = [](const FlameMetrics& m) {
                py::dict d;
                for_each_flame_metric(m, [&](const char* name, auto value, const char*) { d[name] = value; });
                return d;
            };
            py::dict result;
            result["frames"] = as_array(looped);
            result["first"] = K;
            result["metrics"] = as_dict(loop_metrics);
            result["emitter"] = py::make_tuple(py::make_tuple(o.emitter.centre.x, o.emitter.centre.y, o.emitter.centre.z),
                                               o.emitter.radius, o.emitter.height);
            if (input_source) {
                result["input_frames"] = as_array(driven);
                result["input_metrics"] = as_dict(input_metrics);
            }
            return result;
        },
        flame_sig
            .doc("The flame a loop drives (a Field, or frames (K, nz, ny, nx, 3) placed by origin, voxel_size and "
                 "fps): heat and smoke from an emitter (default: a sphere at the flow line's first point, radius half a "
                 "block side) carried by the loop, warmed up for one period, then `periods` periods rendered along "
                 "`axis`. With input frames, also the flame they drive from `start`, played once, and the measures "
                 "against it. Returns a dict: frames (T, H, W, 3) uint8 RGB, first (the time of frames[0]), metrics "
                 "(flame_jerk_prominence, flame_worst_frame, flame_seam_jerk, flame_brightness_drift, "
                 "flame_height_drift, flame_jerk_median, input_flame_jerk_median), emitter ((x, y, z), radius, "
                 "height), and with input: input_frames, input_metrics. Without input the measures are against the "
                 "loop's own flame.")
            .c_str());
}

}  // namespace loopfield::python
