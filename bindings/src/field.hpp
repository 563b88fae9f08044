// loopfield Python module — loopfield.Field and loopfield.FramePlayer, and open().
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "arguments.hpp"
#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"

namespace loopfield::python {

/// The border modes by name ("clamp", "zero"); parse_border throws Error listing them.
Border parse_border(const std::string& name);
const char* border_name(Border b);
/// The `border` keyword, with the sampler's default.
Param border_param();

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

/// A loop for metrics: a Field (its decoded frames) or an array of frames on the input's grid.
std::unique_ptr<FrameSource> loop_source(const py::object& loop, const Grid& grid, double fps, FrameArray& keep);

/// Adds Field, FramePlayer and open() to the module.
void bind_field(py::module_& m);

}  // namespace loopfield::python
