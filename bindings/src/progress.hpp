// loopfield Python module — a bake's progress and cancelling as Python sees them.
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <optional>

#include "loopfield/bake.hpp"
#include "loopfield/error.hpp"

namespace loopfield::python {

namespace py = pybind11;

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

}  // namespace loopfield::python
