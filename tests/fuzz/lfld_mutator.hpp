// A libFuzzer custom mutator for .lfld images (docs/format.md): mutates, then usually repairs
// the checksums, so mutations reach the checks and decoders behind the CRCs instead of being
// refused at the header CRC. Include it in exactly one translation unit of a fuzz target.
//
// Repaired in dependency order: the file size field, each unit's CRC (unit table entries that
// lie inside the payload), the unit table's, the provenance's and the payload's section CRCs,
// then the header CRC. Inputs kept by libFuzzer are the repaired bytes, so a crash input
// reproduces without the mutator.
#pragma once

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace loopfield::fuzz {

namespace lfld {

constexpr std::size_t header_bytes = 256, section_table = 136, section_entry = 24, unit_entry = 24;

template <class T>
T get(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
template <class T>
void put(std::uint8_t* p, T v) {
    std::memcpy(p, &v, sizeof v);
}

inline std::uint32_t crc(const std::uint8_t* p, std::size_t n) {
    return std::uint32_t(crc32(crc32(0L, Z_NULL, 0), p, uInt(n)));
}

struct Section {
    std::uint64_t offset, size;
    bool inside(std::size_t file) const { return offset <= file && size <= file - offset; }
};

inline Section section(const std::uint8_t* d, int s) {
    const std::uint8_t* e = d + section_table + section_entry * std::size_t(s);
    return {get<std::uint64_t>(e), get<std::uint64_t>(e + 8)};
}

/// Makes every checksum (and the file size field) agree with the bytes, as far as the
/// section table can be followed.
inline void repair(std::uint8_t* d, std::size_t n, bool fix_size) {
    if (n < header_bytes) return;
    if (fix_size) put<std::uint64_t>(d + 16, n);
    const Section units = section(d, 0), payload = section(d, 2);
    if (units.inside(n) && payload.inside(n)) {
        const std::size_t count = std::size_t(units.size / unit_entry);
        for (std::size_t u = 0; u < count && u < 100000; ++u) {
            std::uint8_t* e = d + units.offset + u * unit_entry;
            const std::uint64_t off = get<std::uint64_t>(e);
            const std::uint32_t size = get<std::uint32_t>(e + 8);
            if (off <= payload.size && size <= payload.size - off)
                put<std::uint32_t>(e + 12, crc(d + payload.offset + off, size));
        }
    }
    for (int s = 0; s < 3; ++s) {
        const Section sec = section(d, s);
        if (sec.inside(n))
            put<std::uint32_t>(d + section_table + section_entry * std::size_t(s) + 16, crc(d + sec.offset, sec.size));
    }
    put<std::uint32_t>(d + header_bytes - 4, crc(d, header_bytes - 4));
}

/// LLVMFuzzerMutate on [begin, begin + len) without changing the input's size.
inline void mutate_region(std::uint8_t* d, std::size_t begin, std::size_t len) {
    if (len == 0) return;
    std::vector<std::uint8_t> keep(d + begin, d + begin + len);
    const std::size_t got = LLVMFuzzerMutate(d + begin, len, len);
    if (got < len) std::memcpy(d + begin + got, keep.data() + got, len - got);
}

inline std::size_t mutate(std::uint8_t* d, std::size_t size, std::size_t max_size, unsigned seed) {
    std::minstd_rand rng(seed);
    const unsigned pick = rng() % 16;
    if (size < header_bytes || pick == 0) return LLVMFuzzerMutate(d, size, max_size);  // checksums left wrong
    if (pick <= 4) {  // the header's fields only (dims, K, codec, brick, group, sizes, sections)
        mutate_region(d, 0, header_bytes - 4);
    } else if (pick <= 10) {  // one unit's bytes, or its table entry
        const Section units = section(d, 0), payload = section(d, 2);
        const std::size_t count = units.inside(size) ? std::size_t(units.size / unit_entry) : 0;
        if (count == 0 || !payload.inside(size)) return LLVMFuzzerMutate(d, size, max_size);
        const std::size_t u = rng() % count;
        std::uint8_t* e = d + units.offset + u * unit_entry;
        const std::uint64_t off = get<std::uint64_t>(e);
        const std::uint32_t len = get<std::uint32_t>(e + 8);
        if (pick == 10 || !(off <= payload.size && len <= payload.size - off))
            mutate_region(d, std::size_t(units.offset + u * unit_entry), unit_entry);
        else
            mutate_region(d, std::size_t(payload.offset + off), len);
    } else if (pick == 11) {  // the provenance JSON
        const Section prov = section(d, 1);
        if (prov.inside(size)) mutate_region(d, std::size_t(prov.offset), std::size_t(prov.size));
    } else {  // anywhere, the size may change
        size = LLVMFuzzerMutate(d, size, max_size);
    }
    repair(d, size, rng() % 8 != 0);
    return size;
}

}  // namespace lfld
}  // namespace loopfield::fuzz

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
    return loopfield::fuzz::lfld::mutate(data, size, max_size, seed);
}
