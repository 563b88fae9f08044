// loopfield C ABI — baked fields: open, save, query, sample, decode.
#include <cmath>
#include <string>

#include "errors.hpp"
#include "handles.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/error.hpp"
#include "options.hpp"

using namespace loopfield;
using namespace loopfield::capi;

namespace {

lf_field_t& deref(lf_field field) {
    require(field, "field");
    return *field;
}

// "nan", "inf" or "-inf", for messages about a non-finite value.
std::string non_finite_name(double v) { return std::isnan(v) ? "nan" : v < 0 ? "-inf" : "inf"; }

void require_finite_time(double t) {
    if (!std::isfinite(t)) throw Failure(LF_ERROR_INVALID_ARGUMENT, "t is " + non_finite_name(t) + ", not finite");
}

void require_finite_point(const float* xyz) {
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(xyz[i]))
            throw Failure(LF_ERROR_INVALID_ARGUMENT,
                          "xyz[" + std::to_string(i) + "] is " + non_finite_name(xyz[i]) + ", not a finite coordinate");
}

// The checks every single-point sampling call makes, before it takes a sampler.
void check_sample(double t, const float* xyz, const float* out) {
    require(xyz, "xyz");
    require(out, "out");
    require_finite_time(t);
    require_finite_point(xyz);
}

void check_sample_batch(double t, const float* xyz, uint64_t count, const float* out) {
    if (count > 0) {
        require(xyz, "xyz");
        require(out, "out");
    }
    require_finite_time(t);
}

void sample_one(Sampler& sampler, double t, const float* xyz, float* out) {
    const glm::vec3 v = sampler.sample(t, glm::dvec3(xyz[0], xyz[1], xyz[2]));
    out[0] = v.x;
    out[1] = v.y;
    out[2] = v.z;
}

// Frame k and a caller buffer of `count` elements for 3 * voxels values.
void check_decode(const Field& f, int32_t k, const void* out, uint64_t count) {
    require(out, "out");
    if (k < 0 || k >= f.frame_count())
        throw Failure(LF_ERROR_OUT_OF_RANGE,
                      "frame " + std::to_string(k) + " is outside [0, " + std::to_string(f.frame_count()) + ")");
    const std::uint64_t needed = std::uint64_t(f.grid().voxel_count()) * 3;
    if (count < needed)
        throw Failure(LF_ERROR_BUFFER_TOO_SMALL,
                      "the buffer holds " + std::to_string(count) + " values, a frame needs " + std::to_string(needed));
}

/// The handle of a field just opened with options `o` (checked, sampler options first):
/// with o.verify every unit is checked and decoded now, the open failing naming the unit.
lf_field opened_field_handle(std::shared_ptr<const Field> field, const lf_field_options& o, const SamplerOptions& s) {
    if (o.decode_threads < 0)
        throw Failure(LF_ERROR_INVALID_ARGUMENT, "lf_field_options.decode_threads is " +
                                                     std::to_string(o.decode_threads) + ", must be 0 (all cores) or more");
    if (o.verify) field->verify();
    return new_field_handle(std::move(field), s, o.decode_threads);
}

}  // namespace

extern "C" {

LF_API lf_result LF_CALL lf_field_options_default(lf_field_options* options) {
    LF_ENTRY_BEGIN
    write_defaults(options, default_field_options(), older_field_options_sizes);
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_field_open(uint32_t header_version, const char* path, const lf_field_options* options,
                                       lf_field* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    check_header_version(header_version);
    require(path, "path");
    const lf_field_options o = read_field_options(options);
    const SamplerOptions s = to_sampler_options(o);
    // Read by default: a mapped file truncated under the field would end the process (SIGBUS).
    *out = opened_field_handle(Field::open(path, o.map ? FileAccess::map : FileAccess::read), o, s);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_field_open_memory(uint32_t header_version, const void* data, uint64_t bytes,
                                              int32_t buffer_mode, const lf_field_options* options, lf_field* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    check_header_version(header_version);
    require(data, "data");
    const lf_field_options o = read_field_options(options);
    const SamplerOptions s = to_sampler_options(o);
    const BufferMode mode = to_buffer_mode(buffer_mode);
    if (mode == BufferMode::borrow && reinterpret_cast<std::uintptr_t>(data) % 8 != 0)
        throw Failure(LF_ERROR_INVALID_ARGUMENT, "a borrowed asset must be 8-byte aligned");
    *out = opened_field_handle(Field::from_memory(data, std::size_t(bytes), mode), o, s);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_field_save(lf_field field, const char* path) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    require(path, "path");
    f.field->save(path);
    LF_ENTRY_END(LF_ERROR_IO)
}

LF_API lf_result LF_CALL lf_field_get_asset(lf_field field, const void** data, uint64_t* bytes) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    require(data, "data");
    require(bytes, "bytes");
    *data = f.field->data();
    *bytes = f.field->byte_size();
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_field_get_info(lf_field field, lf_field_info* out) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    const Field& x = *f.field;
    lf_field_info info{};
    info.frame_count = x.frame_count();
    info.fps = x.fps();
    info.grid = from_grid(x.grid());
    for (int i = 0; i < 3; ++i) {
        info.bounds_min[i] = x.bounds_min()[i];
        info.bounds_max[i] = x.bounds_max()[i];
    }
    info.codec = std::int32_t(x.codec());
    info.tolerance = x.tolerance();
    info.max_speed = x.max_speed();
    info.max_rel_error = x.max_rel_error();
    info.asset_bytes = x.byte_size();
    info.dense_bytes = x.dense_bytes();
    info.border = std::int32_t(f.samplers.options().border);
    write_struct(out, info, "out");
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_field_get_provenance(lf_field field, const char** json) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    require(json, "json");
    *json = f.field->provenance_json().c_str();
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sample(lf_field field, double t, const float* xyz, float* out) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    check_sample(t, xyz, out);
    SamplerPool::Lease sampler(f.samplers);
    sample_one(*sampler, t, xyz, out);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_sample_batch(lf_field field, double t, const float* xyz, uint64_t count, float* out) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    check_sample_batch(t, xyz, count, out);
    SamplerPool::Lease sampler(f.samplers);
    sampler->sample_batch(t, xyz, std::size_t(count), out);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_sampler_create(lf_field field, const lf_field_options* options, lf_sampler* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    lf_field_t& f = deref(field);
    const SamplerOptions sampler_options =
        options ? to_sampler_options(read_field_options(options)) : f.samplers.options();
    *out = new lf_sampler_t{Sampler(f.field, sampler_options)};
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_sampler_sample(lf_sampler sampler, double t, const float* xyz, float* out) {
    LF_ENTRY_BEGIN
    require(sampler, "sampler");
    check_sample(t, xyz, out);
    sample_one(sampler->sampler, t, xyz, out);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_sampler_sample_batch(lf_sampler sampler, double t, const float* xyz, uint64_t count,
                                                 float* out) {
    LF_ENTRY_BEGIN
    require(sampler, "sampler");
    check_sample_batch(t, xyz, count, out);
    sampler->sampler.sample_batch(t, xyz, std::size_t(count), out);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_sampler_release(lf_sampler sampler) {
    LF_ENTRY_BEGIN
    delete sampler;
    LF_ENTRY_END(LF_ERROR_INTERNAL)
}

LF_API lf_result LF_CALL lf_field_decode_frame(lf_field field, int32_t k, float* out, uint64_t float_count) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    check_decode(*f.field, k, out, float_count);
    f.field->decode_frame(k, out, f.decode_threads);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_field_decode_frame_half(lf_field field, int32_t k, uint16_t* out, uint64_t half_count) {
    LF_ENTRY_BEGIN
    lf_field_t& f = deref(field);
    check_decode(*f.field, k, out, half_count);
    f.field->decode_frame_half(k, out, f.decode_threads);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_player_create(lf_field field, lf_player* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    lf_field_t& f = deref(field);
    *out = new lf_player_t{FramePlayer(f.field, f.decode_threads)};
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_player_decode_frame(lf_player player, int32_t k, float* out, uint64_t float_count) {
    LF_ENTRY_BEGIN
    require(player, "player");
    check_decode(player->player.field(), k, out, float_count);
    player->player.decode_frame(k, out);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_player_decode_frame_half(lf_player player, int32_t k, uint16_t* out, uint64_t half_count) {
    LF_ENTRY_BEGIN
    require(player, "player");
    check_decode(player->player.field(), k, out, half_count);
    player->player.decode_frame_half(k, out);
    LF_ENTRY_END(LF_ERROR_INVALID_ASSET)
}

LF_API lf_result LF_CALL lf_player_release(lf_player player) {
    LF_ENTRY_BEGIN
    delete player;
    LF_ENTRY_END(LF_ERROR_INTERNAL)
}

LF_API lf_result LF_CALL lf_field_retain(lf_field field) {
    LF_ENTRY_BEGIN
    deref(field).references.fetch_add(1, std::memory_order_relaxed);
    LF_ENTRY_END(LF_ERROR_INTERNAL)
}

LF_API lf_result LF_CALL lf_field_release(lf_field field) {
    LF_ENTRY_BEGIN
    if (field && field->references.fetch_sub(1, std::memory_order_acq_rel) == 1) delete field;
    LF_ENTRY_END(LF_ERROR_INTERNAL)
}

}  // extern "C"
