// loopfield platform layer — the name of a file being written before it replaces its target.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace loopfield::platform {

/// "<target>.tmp-" and 16 random hex digits; the generator is seeded per thread from the system's
/// entropy and `process_id`, so processes and threads writing beside one target never collide.
inline std::string temp_name_for(const std::string& target, std::uint64_t process_id) {
    thread_local std::mt19937_64 bits{(std::uint64_t(std::random_device{}()) << 32) ^ std::random_device{}() ^ process_id};
    static const char digits[] = "0123456789abcdef";
    std::string name = target + ".tmp-";
    std::uint64_t r = bits();
    for (int i = 0; i < 16; ++i, r >>= 4) name.push_back(digits[r & 15]);
    return name;
}

}  // namespace loopfield::platform
