// loopfield Python module — the argument layer every binding shares: each argument parsed by
// name with a message that names it (a wrong type, an unknown keyword, a missing argument, an
// array of the wrong dtype or shape), and the docstrings several functions share.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>  // in every file of the module: one set of type casters

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/flowline.hpp"
#include "loopfield/frame_sources.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::python {

namespace py = pybind11;

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
/// The flow line as float64 so that points given in double are not rounded to float.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_string(const py::array& a);

// Through NumPy's own attribute: pybind11 < 2.12 reads some descriptor fields wrongly under NumPy 2.
std::string dtype_name(const py::array& a);
std::string dtype_kind(const py::array& a);
py::object numpy_attr(const char* name);

/// A value as an error message shows it: its type, and its repr when that is short and is a
/// scalar's; never an array's or a container's contents.
std::string describe_value(const py::handle& v);

[[noreturn]] void overflow_error(const std::string& message);

// ---- scalar arguments: each names the argument when refused ----

long long integer_argument(const py::handle& v, const std::string& name);

int int_argument(const py::handle& v, const std::string& name);

double number_argument(const py::handle& v, const std::string& name);

std::string str_argument(const py::handle& v, const std::string& name);

bool bool_argument(const py::handle& v, const std::string& name);

bool is_path(const py::handle& v);

/// A path: str, bytes or os.PathLike (pathlib.Path), through os.fspath.
std::string path_argument(const py::handle& v, const std::string& name);

/// Three numbers (x, y, z): a list, a tuple or an array of 3.
glm::dvec3 point_argument(const py::handle& v, const std::string& name);

// ---- the argument parser ----

struct Param {
    std::string name;
    std::string type;         // as the signature line shows it
    py::object fallback;      // the default; null: required
    std::string shown = {};   // the default as shown; empty: its repr
};

inline Param required(std::string name, std::string type) { return {std::move(name), std::move(type), py::object()}; }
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

// ---- arrays: the dtype rule ----

/// The dtype rule of every array argument (README, "From Python"): a NumPy array, or anything
/// NumPy reads as one, of a floating dtype: float32 is used as is (copied only when not
/// C-contiguous), float16 and float64 are converted to float32 with a copy. Integer, bool, complex
/// and other dtypes are refused naming the dtype. A list or tuple of numbers is read as floats.
/// Returns the array as given (no copy yet: the caller checks its shape first).
py::array array_argument(const py::handle& value, const std::string& name, const std::string& shape);

/// Frames as (F, nz, ny, nx, 3) float32 on a grid placed by origin and voxel size.
struct FrameArray {
    FloatArray array;
    Grid grid;
    int frames = 0;
};

/// `what` names the argument; `axis0` the first axis ("F": input frames, "K": a loop, at least 2).
FrameArray frame_array(const py::handle& frames, const std::string& what, const std::string& axis0,
                       const glm::dvec3& origin, double voxel_size);

BorrowedSource borrowed_source(const FrameArray& f, double fps);

FlowLine flow_line_argument(const py::handle& flowline);

/// A line to the 'loopfield' logger at INFO.
void log_info(const std::string& line);

// ---- docstrings shared by several functions ----

extern const char* const dtype_rule;
extern const char* const progress_contract;
extern const char* const warning_rule;
extern const char* const input_rule;

}  // namespace loopfield::python
