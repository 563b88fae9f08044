// loopfield — the Python module: NumPy in and out, over the same bake pipeline as the C ABI.
//
// Every public function parses its own arguments (arguments.hpp) instead of pybind11's overload
// matching, whose TypeError prints the repr of every argument given, a frames array included. A
// mistake names the argument: a wrong type, an unknown keyword (with the valid ones), a missing
// argument, an array of the wrong dtype or shape. Each binding file adds one job's functions.
#include <pybind11/pybind11.h>

#include "loopfield/error.hpp"
#include "loopfield/version.hpp"

namespace py = pybind11;

namespace loopfield::python {
void bind_field(py::module_& m);
void bind_bake(py::module_& m);
void bind_metrics(py::module_& m);
#ifdef LOOPFIELD_HAVE_OPENVDB
void bind_vdb(py::module_& m);
#endif
}  // namespace loopfield::python

PYBIND11_MODULE(_loopfield, m) {
    using namespace loopfield;
    m.doc() = "loopfield: seamlessly looping 3D velocity fields (the staggered flow-line method), compressed, sampled";
    m.attr("__version__") = version_string();
    // The signatures are written by each Signature (pybind11's would read "(*args, **kwargs)").
    py::options options;
    options.disable_function_signatures();

    // Cancelled is registered last, so it is tried before its base Error.
    const py::exception<Error>& error = py::register_exception<Error>(m, "Error", PyExc_ValueError);
    py::register_exception<Cancelled>(m, "Cancelled", error.ptr());

    python::bind_metrics(m);
    python::bind_field(m);
    python::bind_bake(m);
#ifdef LOOPFIELD_HAVE_OPENVDB
    python::bind_vdb(m);
#endif
}
