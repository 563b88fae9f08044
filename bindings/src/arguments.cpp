#include "arguments.hpp"

#include <climits>
#include <sstream>

#include "loopfield/error.hpp"

namespace loopfield::python {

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

}  // namespace loopfield::python
