// IEEE float16 conversion, round to nearest even (F. Giesen's branch-light version).
#pragma once

#include <cstdint>
#include <cstring>

namespace loopfield::detail {

inline std::uint16_t float_to_half(float value) {
    std::uint32_t f;
    std::memcpy(&f, &value, 4);
    const std::uint32_t f32_infinity = 255u << 23;
    const std::uint32_t f16_max = (127u + 16u) << 23;
    const std::uint32_t denorm_magic_bits = ((127u - 15u) + (23u - 10u) + 1u) << 23;
    const std::uint32_t sign = f & 0x80000000u;
    f ^= sign;
    std::uint16_t h;
    if (f >= f16_max) {
        h = f > f32_infinity ? 0x7e00 : 0x7c00;
    } else if (f < (113u << 23)) {  // result is subnormal or zero: let float addition round
        float x, magic;
        std::memcpy(&x, &f, 4);
        std::memcpy(&magic, &denorm_magic_bits, 4);
        x += magic;
        std::memcpy(&f, &x, 4);
        h = std::uint16_t(f - denorm_magic_bits);
    } else {
        const std::uint32_t mantissa_odd = (f >> 13) & 1u;
        f += (std::uint32_t(15 - 127) << 23) + 0xfffu;
        f += mantissa_odd;
        h = std::uint16_t(f >> 13);
    }
    return std::uint16_t(h | (sign >> 16));
}

inline float half_to_float(std::uint16_t h) {
    const std::uint32_t shifted_exp = 0x7c00u << 13;
    std::uint32_t o = (h & 0x7fffu) << 13;
    const std::uint32_t exp = shifted_exp & o;
    o += (127u - 15u) << 23;
    if (exp == shifted_exp) {
        o += (128u - 16u) << 23;  // Inf or NaN
    } else if (exp == 0) {        // zero or subnormal: renormalise through float subtraction
        o += 1u << 23;
        float x, magic;
        const std::uint32_t magic_bits = 113u << 23;
        std::memcpy(&x, &o, 4);
        std::memcpy(&magic, &magic_bits, 4);
        x -= magic;
        std::memcpy(&o, &x, 4);
    }
    o |= std::uint32_t(h & 0x8000u) << 16;
    float r;
    std::memcpy(&r, &o, 4);
    return r;
}

/// Largest finite float16.
inline constexpr float half_max = 65504.0f;

}  // namespace loopfield::detail
