// loopfield — the Python module: NumPy in and out, over the same bake pipeline as the C ABI.
//
// Every public function parses its own arguments (Signature below) instead of pybind11's
// overload matching, whose TypeError prints the repr of every argument given, a frames array
// included. A mistake names the argument: a wrong type, an unknown keyword (with the valid ones),
// a missing argument, an array of the wrong dtype or shape.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "loopfield/bake.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/coverage.hpp"
#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/flame.hpp"
#include "loopfield/io/input.hpp"
#include "loopfield/metrics.hpp"
#include "loopfield/pipeline.hpp"
#include "loopfield/version.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif
#include "loopfield/frame_sources.hpp"

namespace py = pybind11;
using namespace loopfield;

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
/// The flow line as float64 so that points given in double are not rounded to float.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// loopfield.CoverageWarning, made at import (a strong reference kept for the module's life).
PyObject* coverage_warning = nullptr;

std::string shape_string(const py::array& a) {
    std::ostringstream s;
    s << "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
    s << (a.ndim() == 1 ? ",)" : ")");
    return s.str();
}

// Through NumPy's own attribute: pybind11 < 2.12 reads some descriptor fields wrongly under NumPy 2.
std::string dtype_name(const py::array& a) { return py::str(a.attr("dtype")).cast<std::string>(); }
std::string dtype_kind(const py::array& a) { return a.attr("dtype").attr("kind").cast<std::string>(); }

py::object numpy_attr(const char* name) { return py::module_::import("numpy").attr(name); }

/// A value as an error message shows it: its type, and its repr when that is short and is a
/// scalar's; never an array's or a container's contents.
std::string describe_value(const py::handle& v) {
    PyObject* o = v.ptr();
    if (v.is_none()) return "None";
    if (py::isinstance<py::array>(v)) {
        const auto a = py::reinterpret_borrow<py::array>(v);
        return "an array of dtype " + dtype_name(a) + " shape " + shape_string(a);
    }
    const std::string type = Py_TYPE(o)->tp_name;
    const bool scalar = PyBool_Check(o) || PyLong_Check(o) || PyFloat_Check(o) || PyComplex_Check(o) ||
                        PyUnicode_Check(o) || PyBytes_Check(o) ||
                        py::isinstance(v, numpy_attr("generic"));
    if (scalar) {
        std::string r = py::repr(v).cast<std::string>();
        if (r.size() > 40) r = r.substr(0, 37) + "...";
        return type + " " + r;
    }
    if (PyList_Check(o) || PyTuple_Check(o) || PyDict_Check(o))
        return type + " of " + std::to_string(py::len(v)) + (PyDict_Check(o) ? " keys" : " items");
    return type;
}

[[noreturn]] void overflow_error(const std::string& message) {
    PyErr_SetString(PyExc_OverflowError, message.c_str());
    throw py::error_already_set();
}

bool is_zero_dim_number(const py::handle& v, const char* kinds) {
    if (!py::isinstance<py::array>(v)) return false;
    const auto a = py::reinterpret_borrow<py::array>(v);
    return a.ndim() == 0 && dtype_kind(a).find_first_of(kinds) != std::string::npos;
}

// ---- scalar arguments: each names the argument when refused ----

long long integer_argument(const py::handle& v, const std::string& name) {
    PyObject* o = v.ptr();
    const bool integral =
        PyLong_Check(o) || py::isinstance(v, numpy_attr("integer")) || is_zero_dim_number(v, "iu");
    if (!integral) throw py::type_error(name + ": expected an int, got " + describe_value(v));
    PyObject* index = PyNumber_Index(o);
    if (!index) {
        PyErr_Clear();
        throw py::type_error(name + ": expected an int, got " + describe_value(v));
    }
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(index, &overflow);
    Py_DECREF(index);
    if (overflow) overflow_error(name + ": " + describe_value(v) + " is out of range (an int in [" +
                                 std::to_string(INT_MIN) + ", " + std::to_string(INT_MAX) + "])");
    return x;
}

int int_argument(const py::handle& v, const std::string& name) {
    const long long x = integer_argument(v, name);
    if (x < INT_MIN || x > INT_MAX)
        overflow_error(name + ": " + std::to_string(x) + " is out of range (an int in [" + std::to_string(INT_MIN) +
                       ", " + std::to_string(INT_MAX) + "])");
    return int(x);
}

double number_argument(const py::handle& v, const std::string& name) {
    PyObject* o = v.ptr();
    const bool number = PyFloat_Check(o) || PyLong_Check(o) || py::isinstance(v, numpy_attr("floating")) ||
                        py::isinstance(v, numpy_attr("integer")) || is_zero_dim_number(v, "fiu");
    if (!number) throw py::type_error(name + ": expected a number, got " + describe_value(v));
    const double x = PyFloat_AsDouble(o);
    if (x == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        overflow_error(name + ": " + describe_value(v) + " is out of range for a float");
    }
    return x;
}

std::string str_argument(const py::handle& v, const std::string& name) {
    if (!PyUnicode_Check(v.ptr())) throw py::type_error(name + ": expected a str, got " + describe_value(v));
    return v.cast<std::string>();
}

bool bool_argument(const py::handle& v, const std::string& name) {
    if (PyBool_Check(v.ptr())) return v.ptr() == Py_True;
    if (py::isinstance(v, numpy_attr("bool_"))) return PyObject_IsTrue(v.ptr()) == 1;
    throw py::type_error(name + ": expected True or False, got " + describe_value(v));
}

bool is_path(const py::handle& v) {
    return PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()) || py::hasattr(v, "__fspath__");
}

/// A path: str, bytes or os.PathLike (pathlib.Path), through os.fspath.
std::string path_argument(const py::handle& v, const std::string& name) {
    const py::module_ os = py::module_::import("os");
    py::object p;
    if (is_path(v)) {
        try {
            p = os.attr("fspath")(v);
            if (PyBytes_Check(p.ptr())) p = os.attr("fsdecode")(p);
        } catch (py::error_already_set&) {
            p = py::object();
        }
    }
    if (!p || !PyUnicode_Check(p.ptr()))
        throw py::type_error(name + ": expected a path (str or os.PathLike), got " + describe_value(v));
    return p.cast<std::string>();
}

/// Three numbers (x, y, z): a list, a tuple or an array of 3.
glm::dvec3 point_argument(const py::handle& v, const std::string& name) {
    if (PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()) || !PySequence_Check(v.ptr()))
        throw py::type_error(name + ": expected 3 numbers (x, y, z), got " + describe_value(v));
    const auto s = py::reinterpret_borrow<py::sequence>(v);
    if (s.size() != 3) throw Error(name + ": expected 3 values (x, y, z), got " + std::to_string(s.size()));
    return {number_argument(s[0], name + "[0]"), number_argument(s[1], name + "[1]"),
            number_argument(s[2], name + "[2]")};
}

// ---- the argument parser ----

struct Param {
    std::string name;
    std::string type;         // as the signature line shows it
    py::object fallback;      // the default; null: required
    std::string shown = {};   // the default as shown; empty: its repr
};

Param required(std::string name, std::string type) { return {std::move(name), std::move(type), py::object()}; }
template <class T>
Param optional(std::string name, std::string type, const T& fallback, std::string shown = {}) {
    py::object value;
    if constexpr (std::is_base_of_v<py::handle, T>) value = py::reinterpret_borrow<py::object>(fallback);
    else value = py::cast(fallback);
    return {std::move(name), std::move(type), std::move(value), std::move(shown)};
}

class Args;

/// A function's parameters: positional-or-keyword ones, then keyword-only ones. bind() checks a
/// call against them as Python does, with messages that name arguments and show no values.
class Signature {
public:
    Signature(std::string name, std::vector<Param> positional, std::vector<Param> keywords, std::string returns)
        : name_(std::move(name)), positional_(std::move(positional)), keywords_(std::move(keywords)),
          returns_(std::move(returns)) {}

    /// "bake(frames: ..., *, loop: int = 60, ...) -> Field", the first line of the docstring.
    std::string text() const {
        std::string s = name_.substr(name_.rfind('.') + 1) + "(";
        bool first = true;
        auto add = [&](const Param& p) {
            s += (first ? "" : ", ") + p.name + ": " + p.type;
            if (p.fallback) s += " = " + (p.shown.empty() ? py::repr(p.fallback).cast<std::string>() : p.shown);
            first = false;
        };
        for (const Param& p : positional_) add(p);
        if (!keywords_.empty()) {
            s += first ? "*" : ", *";
            first = false;
        }
        for (const Param& p : keywords_) add(p);
        return s + ") -> " + returns_;
    }

    std::string doc(const std::string& description) const { return text() + "\n\n" + description; }

    Args bind(const py::args& args, const py::kwargs& kwargs) const;

    const std::string& name() const { return name_; }
    std::size_t size() const { return positional_.size() + keywords_.size(); }
    const Param& param(std::size_t i) const {
        return i < positional_.size() ? positional_[i] : keywords_[i - positional_.size()];
    }
    std::size_t index(const std::string& name) const {
        for (std::size_t i = 0; i < size(); ++i)
            if (param(i).name == name) return i;
        throw std::logic_error("loopfield module: no parameter " + name + " in " + name_);
    }

private:
    std::string name_;
    std::vector<Param> positional_, keywords_;
    std::string returns_;
    friend class Args;
};

/// The arguments of one call, by name: as given, or their defaults.
class Args {
public:
    Args(const Signature& s, std::vector<py::object> values, std::vector<bool> given)
        : s_(&s), values_(std::move(values)), given_(std::move(given)) {}
    py::object operator[](const std::string& name) const { return values_[s_->index(name)]; }
    bool given(const std::string& name) const { return given_[s_->index(name)]; }

    int i(const std::string& n) const { return int_argument((*this)[n], n); }
    double d(const std::string& n) const { return number_argument((*this)[n], n); }
    std::string s(const std::string& n) const { return str_argument((*this)[n], n); }
    bool b(const std::string& n) const { return bool_argument((*this)[n], n); }
    std::string path(const std::string& n) const { return path_argument((*this)[n], n); }
    glm::dvec3 point(const std::string& n) const { return point_argument((*this)[n], n); }
    std::optional<double> optional_d(const std::string& n) const {
        const py::object v = (*this)[n];
        if (v.is_none()) return std::nullopt;
        return number_argument(v, n);
    }
    std::optional<std::string> optional_s(const std::string& n) const {
        const py::object v = (*this)[n];
        if (v.is_none()) return std::nullopt;
        return str_argument(v, n);
    }
    /// None or a callable.
    py::object callback(const std::string& n) const {
        py::object v = (*this)[n];
        if (!v.is_none() && !PyCallable_Check(v.ptr()))
            throw py::type_error(n + ": expected a callable, progress(done, total), or None; got " + describe_value(v));
        return v;
    }

private:
    const Signature* s_;
    std::vector<py::object> values_;
    std::vector<bool> given_;
};

Args Signature::bind(const py::args& args, const py::kwargs& kwargs) const {
    std::vector<py::object> values(size());
    std::vector<bool> given(size(), false);
    const std::string call = name_ + "()";
    if (args.size() > positional_.size()) {
        std::string names;
        for (const Param& p : positional_) names += (names.empty() ? "" : ", ") + p.name;
        const std::size_t n = positional_.size();
        std::string m = call + " takes " + std::to_string(n) + " positional argument" + (n == 1 ? "" : "s") +
                        (n ? " (" + names + ")" : "") + " but " + std::to_string(args.size()) + " were given";
        if (!keywords_.empty()) m += "; the others are keywords, e.g. " + keywords_.front().name + "=...";
        throw py::type_error(m);
    }
    for (std::size_t i = 0; i < args.size(); ++i) {
        values[i] = py::reinterpret_borrow<py::object>(args[i]);
        given[i] = true;
    }
    for (const auto& item : kwargs) {
        const std::string key = py::str(item.first).cast<std::string>();
        std::size_t i = 0;
        while (i < size() && param(i).name != key) ++i;
        if (i == size()) {
            py::list names;
            std::string list;
            for (std::size_t j = 0; j < size(); ++j) {
                names.append(param(j).name);
                list += (j ? ", " : "") + param(j).name;
            }
            std::string m = call + " got an unexpected keyword argument '" + key + "'";
            const py::list close = py::module_::import("difflib").attr("get_close_matches")(key, names, 1);
            if (!close.empty()) m += " (did you mean '" + close[0].cast<std::string>() + "'?)";
            throw py::type_error(m + "; its arguments: " + list);
        }
        if (given[i]) throw py::type_error(call + " got multiple values for argument '" + key + "'");
        values[i] = py::reinterpret_borrow<py::object>(item.second);
        given[i] = true;
    }
    for (std::size_t i = 0; i < size(); ++i) {
        if (given[i]) continue;
        if (!param(i).fallback) throw py::type_error(call + " missing required argument '" + param(i).name + "'");
        values[i] = param(i).fallback;
    }
    return Args(*this, std::move(values), std::move(given));
}

// ---- arrays: the dtype rule ----

/// The dtype rule of every array argument (README, "From Python"): a NumPy array, or anything
/// NumPy reads as one, of a floating dtype: float32 is used as is (copied only when not
/// C-contiguous), float16 and float64 are converted to float32 with a copy. Integer, bool, complex
/// and other dtypes are refused naming the dtype. A list or tuple of numbers is read as floats.
/// Returns the array as given (no copy yet: the caller checks its shape first).
py::array array_argument(const py::handle& value, const std::string& name, const std::string& shape) {
    const std::string expected = name + ": expected a float32 array of shape " + shape;
    const bool sequence = PyList_Check(value.ptr()) || PyTuple_Check(value.ptr());
    py::array a;
    if (py::isinstance<py::array>(value)) {
        a = py::reinterpret_borrow<py::array>(value);
    } else if (!PyUnicode_Check(value.ptr()) && !PyBytes_Check(value.ptr()) && !value.is_none()) {
        try {
            a = numpy_attr("asarray")(value);
        } catch (py::error_already_set&) {  // e.g. a ragged list
            throw py::type_error(expected + ", got " + describe_value(value) + " that NumPy cannot read as one");
        }
    }
    if (!a) throw py::type_error(expected + ", got " + describe_value(value));
    const std::string kind = dtype_kind(a);
    if (kind == "f" || (sequence && (kind == "i" || kind == "u"))) return a;
    if (!sequence && !py::isinstance<py::array>(value) && (kind == "O" || kind == "U" || kind == "S" || kind == "V"))
        throw py::type_error(expected + ", got " + describe_value(value));
    throw py::type_error(expected + ", got " + (sequence ? "a " + std::string(Py_TYPE(value.ptr())->tp_name) + " read as " : "") +
                         "dtype " + dtype_name(a) + " shape " + shape_string(a) +
                         (kind == "i" || kind == "u" || kind == "b" ? "; convert with .astype(numpy.float32)" : ""));
}

/// Frames as (F, nz, ny, nx, 3) float32 on a grid placed by origin and voxel size.
struct FrameArray {
    FloatArray array;
    Grid grid;
    int frames = 0;
};

/// `what` names the argument; `axis0` the first axis ("F": input frames, "K": a loop, at least 2).
FrameArray frame_array(const py::handle& frames, const std::string& what, const std::string& axis0,
                       const glm::dvec3& origin, double voxel_size) {
    const std::string shape = "(" + axis0 + ", nz, ny, nx, 3)";
    // Dtype and shape are checked on the array as given, before a conversion could copy a huge one.
    const py::array given = array_argument(frames, what, shape);
    if (given.ndim() != 5 || given.shape(4) != 3)
        throw Error(what + ": expected shape " + shape + ", got " + shape_string(given));
    const char* axis_names[4] = {"frames", "nz", "ny", "nx"};
    for (int i = 0; i < 4; ++i)
        if (given.shape(i) > INT_MAX)
            throw Error(what + ": axis " + std::to_string(i) + " (" + axis_names[i] + ") has " +
                        std::to_string(given.shape(i)) + " entries, more than " + std::to_string(INT_MAX));
    if (axis0 == "K" && given.shape(0) < 2)
        throw Error(what + ": a loop needs K >= 2 frames, got K = " + std::to_string(given.shape(0)) + " (shape " +
                    shape_string(given) + ")");
    FrameArray f;
    f.array = FloatArray::ensure(given);
    if (!f.array) throw py::error_already_set();
    f.frames = int(f.array.shape(0));
    f.grid.dims = {int(f.array.shape(3)), int(f.array.shape(2)), int(f.array.shape(1))};
    f.grid.origin = origin;
    f.grid.voxel_size = voxel_size;
    return f;
}

BorrowedSource borrowed_source(const FrameArray& f, double fps) {
    return BorrowedSource(f.grid, fps, f.array.data(), std::size_t(f.array.size()), f.frames);
}

FlowLine flow_line_argument(const py::handle& flowline) {
    FlowLine line;
    const py::array given = array_argument(flowline, "flowline", "(points, 3)");
    if (given.ndim() != 2 || given.shape(1) != 3)
        throw Error("flowline: expected shape (points, 3), got " + shape_string(given));
    const DoubleArray a = DoubleArray::ensure(given);
    if (!a) throw py::error_already_set();
    for (py::ssize_t i = 0; i < a.shape(0); ++i) line.points.emplace_back(a.at(i, 0), a.at(i, 1), a.at(i, 2));
    return line;
}

void log_info(const std::string& line) {
    py::module_::import("logging").attr("getLogger")("loopfield").attr("info")(line);
}

/// The input of a bake: frames in memory, or a file read frame by frame through the input layer.
struct Input {
    FrameArray array;                     // keeps the frames alive for a borrowed source
    std::unique_ptr<FrameSource> source;
    std::string path;                     // empty for an array
};

Input input_argument(const Args& a) {
    Input in;
    const glm::dvec3 origin = a.point("origin");
    const double voxel_size = a.d("voxel_size");
    const double fps = a.d("fps");
    const py::object frames = a["frames"];
    if (is_path(frames)) {
        in.path = path_argument(frames, "frames");
        io::InputOptions o;
        o.placement.origin = origin;
        o.placement.voxel_size = voxel_size;
        o.fps = fps;
        o.fps_given = a.given("fps");
        io::OpenedInput opened;
        {
            py::gil_scoped_release nogil;
            opened = io::open_input(in.path, o);
        }
        if (!opened.report.empty()) log_info(opened.report);
        in.source = std::move(opened.source);
        return in;
    }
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

/// Progress with the GIL released: the callback takes it back; returning a true value (or
/// raising) cancels, and a raised exception is re-raised after the work stops. Ctrl-C
/// (KeyboardInterrupt) is noticed at each call, with or without a callback.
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
    /// After the work, with the GIL held: re-raises the callback's exception, or Cancelled.
    void rethrow(const char* what = "bake cancelled") {
        if (error_) {
            py::error_already_set e = std::move(*error_);
            error_.reset();
            throw e;
        }
        if (cancel_) throw Cancelled(what);
    }

private:
    py::object callback_;
    std::atomic<bool> cancel_{false};
    std::optional<py::error_already_set> error_;
};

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
    const BakeMemory m = estimate_bake_memory(plan, encode.frames_per_group);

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

// ---- the field ----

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

/// A field and the samplers its calls lease (one per concurrently sampling thread).
// Frame k of `field` as a new (nz, ny, nx, 3) array of `dtype` (float32 or float16), filled by
// decode_f32 or decode_f16 without the GIL.
template <class DecodeF32, class DecodeF16>
py::array decoded_frame(const Field& field, int k, const py::object& dtype, const DecodeF32& decode_f32,
                        const DecodeF16& decode_f16) {
    const Grid& g = field.grid();
    if (k < 0 || k >= field.frame_count())
        throw py::index_error("frame " + std::to_string(k) + " is outside [0, " + std::to_string(field.frame_count()) + ")");
    const std::vector<py::ssize_t> shape{g.dims.z, g.dims.y, g.dims.x, 3};
    py::dtype dt;
    try {
        dt = py::dtype::from_args(dtype);
    } catch (py::error_already_set&) {
        throw py::type_error("dtype: expected numpy.float32 or numpy.float16, got " + describe_value(dtype));
    }
    if (dt.equal(py::dtype::of<float>())) {
        py::array_t<float> out(shape);
        float* o = out.mutable_data();
        py::gil_scoped_release nogil;
        decode_f32(o);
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
        decode_f16(o);
        return out;
    }
    throw Error("frame: dtype must be float32 or float16, got " + py::str(static_cast<const py::handle&>(dt)).cast<std::string>());
}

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
        const py::array given = array_argument(points_in, "points", "(..., 3)");
        if (given.ndim() < 1 || given.shape(given.ndim() - 1) != 3)
            throw Error("points: expected shape (..., 3), got " + shape_string(given));
        const FloatArray points = FloatArray::ensure(given);
        if (!points) throw py::error_already_set();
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
        return decoded_frame(*field_, k, dtype, [&](float* o) { field_->decode_frame(k, o, 0); },
                             [&](std::uint16_t* o) { field_->decode_frame_half(k, o, 0); });
    }

    py::array_t<float> frames() {
        const Grid& g = field_->grid();
        const int K = field_->frame_count();
        py::array_t<float> out(std::vector<py::ssize_t>{K, g.dims.z, g.dims.y, g.dims.x, 3});
        float* o = out.mutable_data();
        py::gil_scoped_release nogil;
        FramePlayer player(field_, 0);  // in order: each frame decodes little more than itself
        for (int k = 0; k < K; ++k) player.decode_frame(k, o + std::size_t(k) * 3 * g.voxel_count());
        return out;
    }

    Border border() const { return samplers_.options().border; }

private:
    std::shared_ptr<const Field> field_;
    SamplerPool samplers_;
};

// A Field's FramePlayer for Python: calls from several threads take turns (the player is one
// consumer's), each decoding without the GIL.
class PyFramePlayer {
public:
    explicit PyFramePlayer(const PyField& field) : player_(field.ptr(), 0) {}

    py::array frame(int k, const py::object& dtype) {
        auto locked = [&](auto decode) {
            std::lock_guard<std::mutex> lock(mutex_);
            decode();
        };
        return decoded_frame(
            player_.field(), k, dtype, [&](float* o) { locked([&] { player_.decode_frame(k, o); }); },
            [&](std::uint16_t* o) { locked([&] { player_.decode_frame_half(k, o); }); });
    }
    std::size_t kept_bytes() {
        std::lock_guard<std::mutex> lock(mutex_);
        return player_.kept_bytes();
    }

private:
    std::mutex mutex_;
    FramePlayer player_;
};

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
    s << "<loopfield.Metrics";
    for_each_metric(m, [&](const char* name, auto value, const char*) { s << " " << name << "=" << value; });
    s << ">";
    return s.str();
}

/// A loop for metrics: a Field (its decoded frames) or an array of frames on the input's grid.
std::unique_ptr<FrameSource> loop_source(const py::object& loop, const Grid& grid, double fps, FrameArray& keep) {
    if (py::isinstance<PyField>(loop)) return std::make_unique<FieldFrameSource>(loop.cast<PyField&>().ptr());
    keep = frame_array(loop, "loop", "K", grid.origin, grid.voxel_size);
    return std::make_unique<BorrowedSource>(borrowed_source(keep, fps));
}

// ---- docstrings shared by several functions ----

const char* const dtype_rule =
    "Arrays: a NumPy array (or anything NumPy reads as one) of a floating dtype. float32 is used as is "
    "(copied only when not C-contiguous); float16 and float64 are converted to float32 with a copy. "
    "Integer, bool and complex arrays are refused (TypeError naming the dtype): convert them yourself, "
    "e.g. frames.astype(numpy.float32). A list or tuple of numbers is read as floats.";

const char* const progress_contract =
    "progress(done, total), if given, is called on the thread that called this function, with the GIL "
    "held, after each output frame (done = 1 .. K, total = K). Returning None or False goes on; a true "
    "value (True) cancels: the work stops before the next frame and loopfield.Cancelled is raised. An "
    "exception the callback raises stops the work and is raised again. Ctrl-C (KeyboardInterrupt) "
    "stops it too, at the next frame, with or without a callback. The GIL is released in between.";

const char* const warning_rule =
    "Before baking, the plan is logged (logger 'loopfield', INFO: its summary, the automatic choices, "
    "the blocks' coverage), and a loopfield.CoverageWarning is issued when the blocks cover less than "
    "half the flow's kinetic energy or more than a quarter of them sit at the grid's edge (as `loopfield "
    "bake` warns). loopfield.plan() returns the same numbers without baking.";

const char* const input_rule =
    "frames: an array (F, nz, ny, nx, 3), or a path (str or os.PathLike) to any input load_frames() "
    "reads, then read frame by frame as the bake needs them; origin and voxel_size place formats that "
    "carry no placement (.npy, .vf, plain EXR), fps overrides a rate the files carry.";

}  // namespace

PYBIND11_MODULE(_loopfield, m) {
    m.doc() = "loopfield: seamlessly looping 3D velocity fields (the staggered flow-line method), compressed, sampled";
    m.attr("__version__") = version_string();
    // The signatures are written by each Signature (pybind11's would read "(*args, **kwargs)").
    py::options options;
    options.disable_function_signatures();

    // Keyword defaults are the core's own, so the module and the C ABI bake the same bytes.
    const BakeOptions bd;
    const ScheduleOptions& sd = bd.schedule;
    const EncodeOptions ed;
    const Grid gd;
    const Sequence qd;
    const SamplerOptions samd;
    const std::string border_default = border_name(samd.border);
    const py::tuple origin_default = py::make_tuple(gd.origin.x, gd.origin.y, gd.origin.z);

    // Cancelled is registered last, so it is tried before its base Error.
    const py::exception<Error>& error = py::register_exception<Error>(m, "Error", PyExc_ValueError);
    py::register_exception<Cancelled>(m, "Cancelled", error.ptr());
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
    };
    const std::vector<Param> encode_params{
        optional("codec", "str", std::string(codec_name(ed.codec))),
        optional("tolerance", "float", ed.tolerance),
        optional("brick", "int", ed.brick),
        optional("frames_per_group", "int", ed.frames_per_group),
        optional("zstd_level", "int", ed.zstd_level),
    };
    const Param progress_param = optional("progress", "Callable[[int, int], bool | None] | None", py::none());
    const Param border_param = optional("border", "str", border_default);
    std::vector<Param> bake_keywords = schedule_params;
    bake_keywords.insert(bake_keywords.end(), encode_params.begin(), encode_params.end());
    bake_keywords.push_back(progress_param);
    bake_keywords.push_back(border_param);
    std::vector<Param> bake_frames_keywords = schedule_params;
    bake_frames_keywords.push_back(progress_param);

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

    const Signature sample_sig("Field.sample", {required("t", "float"), required("points", "numpy.typing.ArrayLike")},
                               {}, "numpy.ndarray");
    const Signature frame_sig("Field.frame",
                              {required("k", "int"), optional("dtype", "numpy.typing.DTypeLike",
                                                              numpy_attr("float32"), "numpy.float32")},
                              {}, "numpy.ndarray");
    const Signature save_sig("Field.save", {required("path", "str | os.PathLike")}, {}, "None");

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
            "to_bytes",
            [](const PyField& f) {
                return py::bytes(reinterpret_cast<const char*>(f.field().data()), f.field().byte_size());
            },
            "to_bytes() -> bytes\n\nThe .lfld asset's bytes, as save() writes them; open() reads them back.")
        .def("__repr__", &repr_field);

    const Signature bake_sig("bake", {required("frames", frames_type)}, bake_keywords, "Field");
    m.def(
        "bake",
        [bake_sig](const py::args& args, const py::kwargs& kwargs) {
            const Args a = bake_sig.bind(args, kwargs);
            const BakeOptions o = bake_options(a);
            const EncodeOptions e = encode_options(a);
            const Border b = parse_border(a.s("border"));
            const py::object progress = a.callback("progress");
            Input in = input_argument(a);
            const Planned p = plan_and_warn(*in.source, o, py::none());
            PyProgress control(progress);
            std::shared_ptr<const Field> field;
            {
                py::gil_scoped_release nogil;
                try {
                    field = bake_field(*in.source, *p.plan, e, control.control(), in.path);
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
                             "sized to cover it). The input needs plan()['plan']['frames_needed'] frames.\n\n") +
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
            Input in = input_argument(a);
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
            Input in = input_argument(a);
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
                     "encoder_bytes; input_loads\n"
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
                              optional("domain", "str", std::string("auto"))},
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
                 "overrides a rate the files carry. What a VDB reader chose is logged to the 'loopfield' logger.")
            .c_str());

    const Signature open_sig("open", {required("source", "str | os.PathLike | bytes | bytearray | memoryview")},
                             {border_param}, "Field");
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
