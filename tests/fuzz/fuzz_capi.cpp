// The C ABI's lf_field_open_memory, as an engine calls it on an asset from its own package:
// open (copy and borrow), info, provenance, asset, sample and sample_batch, decode frames
// (float and half, with right and short buffers), retain/release.
//
// The C ABI never throws; a failure is a result code. LF_ERROR_INTERNAL ("a bug: please
// report") and LF_ERROR_OUT_OF_MEMORY (an allocation the input made) are bugs here, and
// opening bytes that are no valid asset must say LF_ERROR_INVALID_ASSET.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "lfld_mutator.hpp"
#include "loopfield.h"

namespace {

constexpr std::uint64_t kMaxFrameVoxels = std::uint64_t(1) << 20;
constexpr std::uint64_t kMaxDecodedVoxels = std::uint64_t(1) << 22;

void check(lf_result r, const char* call) {
    if (r == LF_ERROR_INTERNAL || r == LF_ERROR_OUT_OF_MEMORY)
        loopfield::fuzz::bug(std::string(call) + " returned " + lf_result_string(r) + ": " + lf_last_error());
    if (r != LF_OK && lf_last_error()[0] == '\0')
        loopfield::fuzz::bug(std::string(call) + " returned " + lf_result_string(r) + " with no message");
}

void exercise(lf_field field) {
    lf_field_info info{};
    info.size = sizeof info;
    lf_result r = lf_field_get_info(field, &info);
    check(r, "lf_field_get_info");
    if (r != LF_OK) loopfield::fuzz::bug("lf_field_get_info failed on an open field");
    const char* json = nullptr;
    check(lf_field_get_provenance(field, &json), "lf_field_get_provenance");
    if (json) (void)std::strlen(json);
    const void* asset = nullptr;
    std::uint64_t bytes = 0;
    check(lf_field_get_asset(field, &asset, &bytes), "lf_field_get_asset");

    const std::uint64_t voxels =
        std::uint64_t(info.grid.dims[0]) * std::uint64_t(info.grid.dims[1]) * std::uint64_t(info.grid.dims[2]);
    if (voxels == 0 || voxels > kMaxFrameVoxels) return;

    // Samples at points in and around the box, at times in and far outside [0, K).
    const double fr[] = {-0.3, 0.0, 0.21, 0.5, 0.9, 1.0, 1.7};
    const double ts[] = {0.0, 0.4, double(info.frame_count) - 0.1, -7.5, 3e10};
    std::vector<float> xyz;
    for (int i = 0; i < 7; ++i) {
        float p[3];
        for (int a = 0; a < 3; ++a)
            p[a] = float(info.bounds_min[a] + (info.bounds_max[a] - info.bounds_min[a]) * fr[(i + 3 * a) % 7]);
        xyz.insert(xyz.end(), p, p + 3);
    }
    const bool sampler_ok =
        loopfield::fuzz::sampler_clear_of_known_nan(info.bounds_min, info.bounds_max, info.grid.voxel_size);
    float out3[3];
    for (double t : ts)
        if (sampler_ok)
        for (std::size_t i = 0; i < xyz.size(); i += 3) check(lf_sample(field, t, &xyz[i], out3), "lf_sample");
    for (int i = 0; i < 3; ++i) xyz.insert(xyz.end(), xyz.begin(), xyz.begin() + 21);  // > 8 points before the NaN
    if (!loopfield::fuzz::skip("sampler-nan")) xyz.insert(xyz.end(), {NAN, 1.0f, -INFINITY});
    std::vector<float> out(xyz.size());
    if (sampler_ok) check(lf_sample_batch(field, 0.5, xyz.data(), xyz.size() / 3, out.data()), "lf_sample_batch");

    std::vector<float> frame(3 * voxels);
    std::vector<std::uint16_t> half(3 * voxels);
    const std::uint64_t budget = kMaxDecodedVoxels / voxels;
    for (std::int32_t k = 0; k < info.frame_count; ++k) {
        if (std::uint64_t(k) >= budget && k != info.frame_count - 1) continue;
        check(lf_field_decode_frame(field, k, frame.data(), frame.size()), "lf_field_decode_frame");
    }
    check(lf_field_decode_frame_half(field, 0, half.data(), half.size()), "lf_field_decode_frame_half");
    r = lf_field_decode_frame(field, 0, frame.data(), frame.size() - 1);
    check(r, "lf_field_decode_frame");
    if (r != LF_ERROR_BUFFER_TOO_SMALL) loopfield::fuzz::bug("a short buffer was not LF_ERROR_BUFFER_TOO_SMALL");
    r = lf_field_decode_frame(field, info.frame_count, frame.data(), frame.size());
    check(r, "lf_field_decode_frame");
    if (r != LF_ERROR_OUT_OF_RANGE) loopfield::fuzz::bug("frame K was not LF_ERROR_OUT_OF_RANGE");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (!loopfield::fuzz::lfld_clear_of_layout_overflow(data, size)) return 0;
    if (size == 0) data = reinterpret_cast<const std::uint8_t*>("");  // a real pointer
    lf_field_options options{};
    check(lf_field_options_default(&options), "lf_field_options_default");
    options.cache_bytes = 1 << 20;

    lf_field field = nullptr;
    lf_result r = lf_field_open_memory(LF_HEADER_VERSION, data, size, LF_BUFFER_COPY, &options, &field);
    check(r, "lf_field_open_memory");
    if (r != LF_OK) {
        if (r != LF_ERROR_INVALID_ASSET)
            loopfield::fuzz::bug(std::string("bad bytes gave ") + lf_result_string(r) + ", not LF_ERROR_INVALID_ASSET");
        if (field) loopfield::fuzz::bug("a failed open left a handle");
        return 0;
    }
    check(lf_field_retain(field), "lf_field_retain");
    exercise(field);
    check(lf_field_release(field), "lf_field_release");
    check(lf_field_release(field), "lf_field_release");

    // Borrowed in place (libFuzzer's buffer is heap memory, 8-byte aligned), border zero.
    options.border = LF_BORDER_ZERO;
    r = lf_field_open_memory(LF_HEADER_VERSION, data, size, LF_BUFFER_BORROW, &options, &field);
    check(r, "lf_field_open_memory");
    if (r == LF_OK) {
        exercise(field);
        check(lf_field_release(field), "lf_field_release");
    } else if (reinterpret_cast<std::uintptr_t>(data) % 8 == 0) {
        loopfield::fuzz::bug("an asset opened as a copy was refused borrowed");
    }
    return 0;
}
