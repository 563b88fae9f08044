// loopfield Python module — bake(), bake_frames(), plan(), encode() and load_frames(): input in, a
// Field or frames out, over the same pipeline as the C ABI.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>
#include <memory>
#include <optional>
#include <sstream>

#include "arguments.hpp"
#include "field.hpp"
#include "progress.hpp"
#include "loopfield/bake.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/coverage.hpp"
#include "loopfield/io/input.hpp"
#include "loopfield/pipeline.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif

namespace loopfield::python {

namespace {

// loopfield.CoverageWarning, made by bind_bake (a strong reference kept for the module's life).
PyObject* coverage_warning = nullptr;

struct Input {
    FrameArray array;                     // keeps the frames alive for a borrowed source
    std::unique_ptr<FrameSource> source;
    std::string path;                     // empty for an array
    std::vector<std::string> channel_names;                // `channels`, in order
    std::vector<std::unique_ptr<ScalarSource>> channels;   // their sources, frame for frame with `source`

    std::vector<ScalarSource*> channel_sources() const {
        std::vector<ScalarSource*> out;
        for (const auto& c : channels) out.push_back(c.get());
        return out;
    }
};

/// `channels`: a list or tuple of grid names (a lone str is refused: it would read as its letters).
std::vector<std::string> channel_names_argument(const py::handle& v) {
    if (!PyList_Check(v.ptr()) && !PyTuple_Check(v.ptr()))
        throw py::type_error("channels: expected a list or tuple of grid names, e.g. ['density', 'flame'], got " +
                             describe_value(v));
    std::vector<std::string> names;
    const auto items = py::reinterpret_borrow<py::sequence>(v);
    for (std::size_t i = 0; i < items.size(); ++i) names.push_back(str_argument(items[i], "channels[" + std::to_string(i) + "]"));
    return names;
}

/// `vdb_out`: the looped VDB sequence's directory, or None; `channels` need one.
std::optional<std::string> vdb_out_argument(const Args& a) {
    const std::optional<std::string> vdb_out =
        a["vdb_out"].is_none() ? std::nullopt : std::optional<std::string>(a.path("vdb_out"));
    if (!channel_names_argument(a["channels"]).empty() && !vdb_out)
        throw Error("channels: they are written into the looped VDB sequence; give vdb_out, a directory");
    return vdb_out;
}

/// The input, and for bake() and plan() its scalar channels.
Input input_argument(const Args& a, bool with_channels) {
    Input in;
    const glm::dvec3 origin = a.point("origin");
    const double voxel_size = a.d("voxel_size");
    const double fps = a.d("fps");
    const std::string velocity_unit = a.s("velocity_unit");
    const double time_scale = a.d("mantaflow_time_scale");
    if (with_channels) in.channel_names = channel_names_argument(a["channels"]);
    const py::object frames = a["frames"];
    if (is_path(frames)) {
        in.path = path_argument(frames, "frames");
        io::InputOptions o;
        o.placement.origin = origin;
        o.placement.voxel_size = voxel_size;
        o.fps = fps;
        o.fps_given = a.given("fps");
        o.vdb_velocity_unit = velocity_unit;
        o.vdb_mantaflow_time_scale = time_scale;
        io::OpenedInput opened;
        {
            py::gil_scoped_release nogil;
            opened = io::open_input(in.path, o);
            in.channels = io::open_channels(opened, in.path, in.channel_names);
        }
        if (!opened.report.empty()) log_info(opened.report);
        in.source = std::move(opened.source);
        return in;
    }
    for (const char* name : {"velocity_unit", "mantaflow_time_scale"})
        if (a.given(name)) throw Error(std::string(name) + ": applies to a VDB cache given by its path, not to an array");
    if (!in.channel_names.empty())
        throw Error("channels: scalar grids are read from a VDB cache given by its path, not from an array");
    in.array = frame_array(frames, "frames", "F", origin, voxel_size);
    in.source = std::make_unique<BorrowedSource>(borrowed_source(in.array, fps));
    return in;
}

// ---- options ----

// loop: K, or (MIN, MAX) to search K in that range; start: a frame, or "auto" to search it.
BakeOptions bake_options(const Args& a) {
    BakeOptions o;
    o.schedule.kind = parse_schedule_kind(a.s("schedule"));
    const py::object loop = a["loop"];
    if (PyTuple_Check(loop.ptr()) || PyList_Check(loop.ptr())) {
        const auto range = py::reinterpret_borrow<py::sequence>(loop);
        if (range.size() != 2)
            throw Error("loop: a search range is (MIN, MAX), got " + std::to_string(range.size()) + " values");
        o.search.loop_min = int_argument(range[0], "loop[0]");
        o.search.loop_max = int_argument(range[1], "loop[1]");
        o.schedule.loop = o.search.loop_min;
    } else {
        if (PyFloat_Check(loop.ptr()) || PyUnicode_Check(loop.ptr()) || loop.is_none())
            throw py::type_error("loop: expected an int K or a range (MIN, MAX), got " + describe_value(loop));
        o.schedule.loop = a.i("loop");
    }
    const py::object start = a["start"];
    if (PyUnicode_Check(start.ptr())) {
        const std::string text = start.cast<std::string>();
        if (text != "auto") throw Error("start: '" + text + "' is not a frame or 'auto'");
        o.search.start = true;
    } else {
        if (PyFloat_Check(start.ptr()) || start.is_none())
            throw py::type_error("start: expected an int frame or 'auto', got " + describe_value(start));
        o.schedule.start = a.i("start");
    }
    o.phase = parse_phase(a.s("phase"));
    o.placement = parse_placement(a.s("placement"));
    o.schedule.blend = a.i("blend");
    o.schedule.step = a["step"].is_none() ? ScheduleOptions::fit_step : a.d("step");
    o.schedule.seam_blend = a.i("seam_blend");
    o.overlap = parse_overlap(a.s("overlap"));
    o.keep_variance = a.b("keep_variance");
    o.project = a.b("project");
    o.projection.faces = face_flows_from_string(a.s("project_faces"));
    const py::object flowline = a["flowline"];
    if (PyUnicode_Check(flowline.ptr())) {
        if (flowline.cast<std::string>() != "auto") throw Error("flowline: a string must be 'auto'");
        o.auto_flowline = true;
    } else if (!flowline.is_none()) {
        o.flowline = flow_line_argument(flowline);
    }
    o.blocks = a.i("blocks");
    o.block_size = a.i("block_size");
    o.fill = parse_fill(a.s("fill"));
    o.threads = a.i("threads");
    return o;
}

EncodeOptions encode_options(const Args& a) {
    EncodeOptions e;
    const std::string codec = a.s("codec");
    e.codec = parse_codec(codec);
    e.tolerance = a.d("tolerance");
    if (a.given("tolerance") && !codec_is_lossy(e.codec))
        throw Error("tolerance: codec '" + codec + "' is lossless and takes no tolerance; leave tolerance out, or "
                    "choose a lossy codec (pred, zfp4d, zfp3d, quant16, quant8)");
    e.brick = a.i("brick");
    e.frames_per_group = a.i("frames_per_group");
    e.threads = a.i("threads");
    e.zstd_level = a.i("zstd_level");
    e.validate();
    return e;
}

// ---- the plan, its coverage and warnings ----

struct Planned {
    std::optional<BakePlan> plan;
    Choice chosen;
    std::optional<BakeCoverage> coverage;  // none when the input is too short for the plan
};

std::vector<std::string> choice_lines(const Choice& c) {
    std::vector<std::string> lines;
    std::istringstream in(c.summary());
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) lines.push_back(line);
    return lines;
}

/// Chooses and plans (the GIL released; Ctrl-C stops it), then measures the blocks' coverage when
/// the input has the frames the plan needs (progress: after each frame read for it), logs the plan
/// to the 'loopfield' logger and issues each coverage warning as a loopfield.CoverageWarning.
Planned plan_and_warn(FrameSource& source, const BakeOptions& options, const py::object& coverage_progress) {
    Planned p;
    {
        PyProgress interrupt{py::none()};
        {
            py::gil_scoped_release nogil;
            try {
                p.plan.emplace(plan_bake(source, options, interrupt.control(), &p.chosen));
            } catch (const Cancelled&) {
            }
        }
        interrupt.rethrow("planning cancelled");
    }
    const BakePlan& plan = *p.plan;
    if (source.frame_count() >= plan.required_frames()) {
        PyProgress progress{coverage_progress};
        {
            py::gil_scoped_release nogil;
            try {
                p.coverage = measure_coverage(source, plan, {}, progress.control());
            } catch (const Cancelled&) {
            }
        }
        progress.rethrow("plan cancelled");
    }
    for (const std::string& line : choice_lines(p.chosen)) log_info("chose   " + line);
    log_info("plan    " + plan.summary());
    if (p.coverage && plan.schedule().options().kind == ScheduleKind::staggered)
        log_info("cover   " + describe(*p.coverage));
    if (p.coverage)
        for (const std::string& w : p.coverage->warnings)
            if (PyErr_WarnEx(coverage_warning, w.c_str(), 1) != 0) throw py::error_already_set();
    return p;
}

py::tuple triple(const glm::dvec3& v) { return py::make_tuple(v.x, v.y, v.z); }
py::tuple triple(const glm::ivec3& v) { return py::make_tuple(v.x, v.y, v.z); }

/// What loopfield.plan() returns: the keys and meanings of `loopfield bake --dry-run --json`
/// (docs/cli.md) without its time estimate; tuples where the JSON has arrays.
py::dict plan_dict(const Input& in, const Planned& p, const EncodeOptions& encode) {
    const BakePlan& plan = *p.plan;
    const ScheduleOptions& so = plan.schedule().options();
    const bool staggered = so.kind == ScheduleKind::staggered;
    const Grid& g = plan.grid();
    const FrameSource& source = *in.source;
    if (!p.coverage)
        throw Error("plan: the plan needs " + std::to_string(plan.required_frames()) + " input frames (start " +
                    std::to_string(so.start) + " + span " + std::to_string(plan.schedule().span()) +
                    "), the input has " + std::to_string(source.frame_count()) + " (" + plan.summary() + ")");
    const BakeCoverage& c = *p.coverage;
    const BakeMemory m = estimate_bake_memory(plan, encode.frames_per_group, int(in.channels.size()));

    py::dict input;
    input["path"] = in.path.empty() ? py::object(py::none()) : py::object(py::str(in.path));
    input["frames"] = source.frame_count();
    input["dims"] = triple(g.dims);
    input["origin"] = triple(g.origin);
    input["voxel_size"] = g.voxel_size;
    input["fps"] = source.fps();

    py::list blocks;
    for (std::size_t i = 0; i < plan.blocks().size(); ++i) {
        const Block& b = plan.blocks()[i];
        py::dict d;
        d["center"] = triple(b.center);
        d["begin"] = triple(b.begin);
        d["end"] = triple(b.end);
        d["phase"] = plan.schedule().phase(int(i));
        blocks.append(d);
    }
    py::dict pl;
    pl["summary"] = plan.summary();
    pl["schedule"] = to_string(so.kind);
    pl["loop"] = plan.frame_count();
    pl["start"] = so.start;
    pl["step"] = staggered ? py::object(py::float_(so.step)) : py::object(py::none());
    pl["seam_blend"] = staggered ? so.seam_blend_frames() : 0;
    pl["frames_needed"] = plan.required_frames();
    pl["frames_available"] = source.frame_count();
    py::dict read;
    read["first"] = c.first_frame;
    read["last"] = c.first_frame + c.frame_count - 1;
    pl["frames_read"] = read;
    pl["block_count"] = plan.blocks().size();
    pl["block_size"] = staggered ? plan.options().block_size : 0;
    pl["blocks"] = blocks;

    py::dict cov;
    cov["voxels"] = c.voxels;
    cov["covered_voxels"] = c.covered_voxels;
    cov["uncovered_voxels"] = c.uncovered_voxels;
    cov["energy_covered"] = c.energy_covered;
    cov["frames_sampled"] = c.frames_sampled;
    cov["edge_blocks"] = c.edge_blocks;
    cov["empty_blocks"] = c.empty_blocks;

    py::dict mem;
    mem["total_bytes"] = m.total_bytes;
    mem["frame_bytes"] = m.frame_bytes;
    mem["peak_input_frames"] = m.peak_input_frames;
    mem["input_bytes"] = m.input_bytes;
    mem["output_bytes"] = m.output_bytes;
    mem["mean_bytes"] = m.mean_bytes;
    mem["plan_bytes"] = m.plan_bytes;
    mem["projection_bytes"] = m.projection_bytes;
    mem["encoder_bytes"] = m.encoder_bytes;
    mem["channel_bytes"] = m.channel_bytes;
    mem["input_loads"] = m.input_loads;

    py::dict out;
    out["input"] = input;
    out["choices"] = choice_lines(p.chosen);
    out["plan"] = pl;
    out["coverage"] = cov;
    out["memory"] = mem;
    out["warnings"] = c.warnings;
    return out;
}

}  // namespace

void bind_bake(py::module_& m) {
    // Keyword defaults are the core's own, so the module and the C ABI bake the same bytes.
    const BakeOptions bd;
    const ScheduleOptions& sd = bd.schedule;
    const EncodeOptions ed;
    const Grid gd;
    const Sequence qd;
    const py::tuple origin_default = py::make_tuple(gd.origin.x, gd.origin.y, gd.origin.z);
    const Param border_param = python::border_param();

    coverage_warning = PyErr_NewExceptionWithDoc(
        "loopfield.CoverageWarning",
        "Issued by bake(), bake_frames() and plan() when the staggered blocks cover less than half the flow's "
        "kinetic energy or pile up at the grid's edge: check the flow line and the voxel size, or use "
        "flowline='auto'. warnings.simplefilter('error', loopfield.CoverageWarning) makes it an error.",
        PyExc_UserWarning, nullptr);
    if (!coverage_warning) throw py::error_already_set();
    m.add_object("CoverageWarning", py::reinterpret_borrow<py::object>(coverage_warning));

    // The parameters of the bake's schedule and placement, shared by bake, bake_frames and plan.
    const std::string frames_type = "numpy.typing.ArrayLike | str | os.PathLike";
    const std::vector<Param> schedule_params{
        optional("loop", "int | tuple[int, int]", sd.loop),
        optional("schedule", "str", std::string(to_string(sd.kind))),
        optional("flowline", "numpy.typing.ArrayLike | str | None", py::none()),
        optional("blocks", "int", bd.blocks),
        optional("block_size", "int", bd.block_size),
        optional("overlap", "str", std::string(to_string(bd.overlap))),
        optional("fill", "str", std::string(to_string(bd.fill))),
        optional("seam_blend", "int", sd.seam_blend),
        optional("keep_variance", "bool", bd.keep_variance),
        optional("project", "bool", bd.project),
        optional("project_faces", "str", describe(bd.projection.faces)),
        optional("phase", "str", std::string(to_string(bd.phase))),
        optional("placement", "str", std::string(to_string(bd.placement))),
        optional("start", "int | str", sd.start),
        optional("blend", "int", sd.blend),
        optional("step", "float | None", py::none()),
        optional("threads", "int", bd.threads),
        optional("origin", "tuple[float, float, float]", origin_default),
        optional("voxel_size", "float", gd.voxel_size),
        optional("fps", "float", qd.fps),
        optional("velocity_unit", "str", std::string("auto")),
        optional("mantaflow_time_scale", "float", 1.0),
    };
    const std::vector<Param> encode_params{
        optional("codec", "str", std::string(codec_name(ed.codec))),
        optional("tolerance", "float", ed.tolerance),
        optional("brick", "int", ed.brick),
        optional("frames_per_group", "int", ed.frames_per_group),
        optional("zstd_level", "int", ed.zstd_level),
    };
    const Param progress_param = optional("progress", "Callable[[int, int], bool | None] | None", py::none());
    std::vector<Param> bake_keywords = schedule_params;
    bake_keywords.insert(bake_keywords.end(), encode_params.begin(), encode_params.end());
    bake_keywords.push_back(progress_param);
    bake_keywords.push_back(border_param);
    bake_keywords.push_back(optional("channels", "list[str] | tuple[str, ...]", py::tuple(), "()"));
    bake_keywords.push_back(optional("vdb_out", "str | os.PathLike | None", py::none()));
    std::vector<Param> bake_frames_keywords = schedule_params;
    bake_frames_keywords.push_back(progress_param);

    const Signature bake_sig("bake", {required("frames", frames_type)}, bake_keywords, "Field");
    m.def(
        "bake",
        [bake_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = bake_sig.bind(args, kwargs);
            const BakeOptions o = bake_options(a);
            const EncodeOptions e = encode_options(a);
            const Border b = parse_border(a.s("border"));
            const py::object progress = a.callback("progress");
            const std::optional<std::string> vdb_out = vdb_out_argument(a);
            Input in = input_argument(a, true);
#ifndef LOOPFIELD_HAVE_OPENVDB
            if (vdb_out) throw Error("vdb_out: this loopfield was built without OpenVDB");
#endif
            const Planned p = plan_and_warn(*in.source, o, py::none());
            PyProgress control(progress);
            std::shared_ptr<const Field> field;
            {
                py::gil_scoped_release nogil;
                try {
#ifdef LOOPFIELD_HAVE_OPENVDB
                    // Frames go to a staging directory, moved into vdb_out once the whole loop is made.
                    std::optional<io::VdbSequenceWriter> vdb;
                    if (vdb_out) {
                        io::VdbWriteOptions w;
                        w.fps = in.source->fps();
                        w.loop_length = p.plan->frame_count();
                        vdb.emplace(*vdb_out, in.source->grid(), w);
                    }
                    const ChannelSink also = [&](int t, const Frame& v, const std::vector<const ScalarFrame*>& s) {
                        if (vdb) vdb->add(t, v, in.channel_names, s);
                    };
                    field = bake_field(*in.source, in.channel_sources(), *p.plan, e, control.control(), in.path, also);
                    if (vdb) vdb->commit();
#else
                    field = bake_field(*in.source, *p.plan, e, control.control(), in.path);
#endif
                } catch (const Cancelled&) {
                }
            }
            control.rethrow();
            return std::make_shared<PyField>(std::move(field), b);
        },
        bake_sig
            .doc(std::string("Bakes a seamless loop of `loop` frames from the input frames and compresses it into "
                             "a Field. Every option of `loopfield bake` is a keyword: loop=(MIN, MAX) and "
                             "start='auto' search them, flowline='auto' places the line up the flow (block_size=0: "
                             "sized to cover it). The input needs plan()['plan']['frames_needed'] frames. With "
                             "vdb_out, a directory, the loop is also written there as an OpenVDB sequence "
                             "(loop.0000.vdb ...), with the scalar grids named in channels (a VDB cache's density, "
                             "temperature, flame) looped by the same schedule; the files appear only once the whole "
                             "loop is made. velocity_unit ('auto', 'world', 'mantaflow') and mantaflow_time_scale "
                             "say how a VDB cache's velocity is read (auto: Mantaflow's units for a Blender fluid "
                             "cache, converted to world units per second with the domain's time scale).\n\n") +
                 input_rule + "\n\n" + warning_rule + "\n\n" + progress_contract + "\n\n" + dtype_rule)
            .c_str());

    const Signature bake_frames_sig("bake_frames", {required("frames", frames_type)}, bake_frames_keywords,
                                    "numpy.ndarray");
    m.def(
        "bake_frames",
        [bake_frames_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = bake_frames_sig.bind(args, kwargs);
            const BakeOptions o = bake_options(a);
            const py::object progress = a.callback("progress");
            Input in = input_argument(a, false);
            const Planned p = plan_and_warn(*in.source, o, py::none());
            const BakePlan& plan = *p.plan;
            const Grid& g = in.source->grid();
            const std::size_t floats = 3 * g.voxel_count();
            py::array_t<float> out(std::vector<py::ssize_t>{plan.frame_count(), g.dims.z, g.dims.y, g.dims.x, 3});
            float* o_data = out.mutable_data();
            PyProgress control(progress);
            {
                py::gil_scoped_release nogil;
                try {
                    bake(*in.source, plan,
                         [&](int t, const Frame& frame) {
                             std::memcpy(o_data + std::size_t(t) * floats, frame.data(), floats * sizeof(float));
                         },
                         control.control());
                } catch (const Cancelled&) {
                }
            }
            control.rethrow();
            return out;
        },
        bake_frames_sig
            .doc(std::string("Bakes the loop into K dense frames, an array (K, nz, ny, nx, 3) float32 (no "
                             "compression); the keywords of bake() without the encoding ones.\n\n") +
                 input_rule + "\n\n" + warning_rule + "\n\n" + progress_contract + "\n\n" + dtype_rule)
            .c_str());

    const Signature plan_sig("plan", {required("frames", frames_type)}, bake_keywords, "dict");
    m.def(
        "plan",
        [plan_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = plan_sig.bind(args, kwargs);
            const BakeOptions o = bake_options(a);
            const EncodeOptions e = encode_options(a);
            parse_border(a.s("border"));
            const py::object progress = a.callback("progress");
            vdb_out_argument(a);  // refused as bake() refuses it
            Input in = input_argument(a, true);
            const Planned p = plan_and_warn(*in.source, o, progress);
            return plan_dict(in, p, e);
        },
        plan_sig
            .doc(std::string(
                     "What bake() would do with the same arguments, without baking: the automatic choices made, "
                     "the plan, what its blocks cover and the memory the bake will hold. Returns a dict with "
                     "the keys of `loopfield bake --dry-run --json` (docs/cli.md), without 'time':\n"
                     "  input: path (None for an array), frames, dims (nx, ny, nz), origin, voxel_size, fps\n"
                     "  choices: one line per automatic choice (flowline='auto', start='auto', ...)\n"
                     "  plan: summary, schedule, loop (K), start, step, seam_blend, frames_needed (start + "
                     "span: the input must have this many), frames_available, frames_read {first, last}, "
                     "block_count, block_size, blocks [{center, begin, end, phase}]\n"
                     "  coverage: voxels, covered_voxels, uncovered_voxels, energy_covered (0..1), "
                     "frames_sampled, edge_blocks, empty_blocks\n"
                     "  memory: total_bytes (bake()'s peak, encoding included) and its parts: frame_bytes, "
                     "peak_input_frames, input_bytes, output_bytes, mean_bytes, plan_bytes, projection_bytes, "
                     "encoder_bytes, channel_bytes; input_loads\n"
                     "  warnings: the coverage warnings, also issued as loopfield.CoverageWarning\n"
                     "Raises loopfield.Error, naming both counts, when the input has fewer frames than the plan "
                     "needs. progress(done, total) is called after each input frame read to measure the "
                     "coverage; a true value cancels (loopfield.Cancelled).\n\n") +
                 input_rule + "\n\n" + dtype_rule)
            .c_str());

    const Signature encode_sig("encode", {required("frames", "numpy.typing.ArrayLike")},
                               {optional("origin", "tuple[float, float, float]", origin_default),
                                optional("voxel_size", "float", gd.voxel_size), optional("fps", "float", qd.fps),
                                encode_params[0], encode_params[1], encode_params[2], encode_params[3],
                                optional("threads", "int", ed.threads), encode_params[4], border_param},
                               "Field");
    m.def(
        "encode",
        [encode_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = encode_sig.bind(args, kwargs);
            const EncodeOptions e = encode_options(a);
            const Border b = parse_border(a.s("border"));
            const FrameArray f = frame_array(a["frames"], "frames", "K", a.point("origin"), a.d("voxel_size"));
            BorrowedSource source = borrowed_source(f, a.d("fps"));
            std::shared_ptr<const Field> field;
            {
                py::gil_scoped_release nogil;
                field = encode_frames(source, e);
            }
            return std::make_shared<PyField>(std::move(field), b);
        },
        encode_sig
            .doc(std::string("Compresses frames (K, nz, ny, nx, 3) that already loop into a Field; K >= 2, as "
                             "bake() makes. A tolerance applies to the lossy codecs only (pred, zfp4d, zfp3d, "
                             "quant16, quant8); given with a lossless one (raw, half) it is refused.\n\n") +
                 dtype_rule)
            .c_str());

#ifdef LOOPFIELD_HAVE_OPENVDB
    io::add_vdb_input();
#endif
    const Signature load_sig("load_frames", {required("path", "str | os.PathLike")},
                             {optional("format", "str | None", py::none()),
                              optional("origin", "tuple[float, float, float]", origin_default),
                              optional("voxel_size", "float", gd.voxel_size), optional("fps", "float | None", py::none()),
                              optional("tiles_x", "int", 0), optional("slices", "int", 0),
                              optional("grid", "str", std::string()), optional("fill_gaps", "bool", false),
                              optional("domain", "str", std::string("auto")),
                              optional("velocity_unit", "str", std::string("auto")),
                              optional("mantaflow_time_scale", "float", 1.0)},
                             "tuple[numpy.ndarray, dict]");
    m.def(
        "load_frames",
        [load_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = load_sig.bind(args, kwargs);
            io::InputOptions o;
            if (const auto format = a.optional_s("format")) o.format = *format;
            o.placement.origin = a.point("origin");
            o.placement.voxel_size = a.d("voxel_size");
            const std::optional<double> fps = a.optional_d("fps");
            o.fps_given = fps.has_value();
            if (fps) o.fps = *fps;
            o.exr_tiles_x = a.i("tiles_x");
            o.exr_slices = a.i("slices");
            o.vdb_grid = a.s("grid");
            o.vdb_fill_gaps = a.b("fill_gaps");
            o.vdb_domain = a.s("domain");
            o.vdb_velocity_unit = a.s("velocity_unit");
            o.vdb_mantaflow_time_scale = a.d("mantaflow_time_scale");
            const std::string file = a.path("path");
            Sequence s;
            std::string report;
            {
                py::gil_scoped_release nogil;
                s = io::load_input(file, o, &report);
            }
            if (!report.empty()) log_info(report);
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
        load_sig
            .doc("Reads input frames from any supported file: .npy, EXR atlases, .vf, .fga (one file, a pattern or a "
                 "directory), .lfld (a baked loop's frames) and VDB caches when built. Returns (frames (F, nz, ny, "
                 "nx, 3) float32, grid), grid a dict of origin, voxel_size and fps that bake(frames, **grid) takes. "
                 "origin and voxel_size place formats that carry no placement (.npy, .vf, plain EXR); fps, given, "
                 "overrides a rate the files carry; velocity_unit and mantaflow_time_scale read a VDB cache's velocity "
                 "as bake() does. What a VDB reader chose is logged to the 'loopfield' logger.")
            .c_str());
}

}  // namespace loopfield::python
