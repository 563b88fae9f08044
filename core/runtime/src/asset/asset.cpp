#include "loopfield/asset.hpp"

#include <zlib.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "format.hpp"
#include "loopfield/error.hpp"

namespace loopfield {

namespace detail {

namespace {

template <class T>
void put(std::uint8_t* base, std::size_t offset, const T& v) {
    std::memcpy(base + offset, &v, sizeof(T));
}
template <class T>
T get(const std::uint8_t* base, std::size_t offset) {
    T v;
    std::memcpy(&v, base + offset, sizeof(T));
    return v;
}

constexpr std::size_t align_up(std::size_t n) { return (n + asset::alignment - 1) / asset::alignment * asset::alignment; }

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace

std::uint32_t checksum(const void* data, std::size_t size) {
    // zlib's CRC-32, fed in chunks because its length argument is 32-bit.
    uLong crc = crc32(0L, Z_NULL, 0);
    const auto* p = static_cast<const Bytef*>(data);
    while (size > 0) {
        const std::size_t n = std::min<std::size_t>(size, 1u << 30);
        crc = crc32(crc, p, uInt(n));
        p += n;
        size -= n;
    }
    return std::uint32_t(crc);
}

UnitLayout make_layout(const Grid& grid, int frame_count, int brick, int frames_per_group) {
    UnitLayout l;
    l.brick = brick;
    l.frames_per_group = frames_per_group;
    l.frame_count = frame_count;
    l.dims = grid.dims;
    // Ceiling divisions in 64 bits: a header's dims or frame count near INT_MAX must not overflow
    // before the unit count is checked against the table.
    for (int a = 0; a < 3; ++a)
        l.bricks[a] = int((std::int64_t(grid.dims[a]) + brick - 1) / std::max(brick, 1));
    l.groups = int((std::int64_t(frame_count) + frames_per_group - 1) / std::max(frames_per_group, 1));
    return l;
}

void write_header(const AssetHeader& h, std::uint8_t out[header_bytes]) {
    std::memset(out, 0, header_bytes);
    std::memcpy(out, asset::magic, 8);
    put(out, 8, h.major);
    put(out, 10, h.minor);
    put(out, 12, std::uint32_t(header_bytes));
    put(out, 16, h.file_bytes);
    for (int a = 0; a < 3; ++a) put(out, 24 + 4 * std::size_t(a), std::int32_t(h.grid.dims[a]));
    put(out, 36, std::int32_t(h.frame_count));
    for (int a = 0; a < 3; ++a) put(out, 40 + 8 * std::size_t(a), h.grid.origin[a]);
    put(out, 64, h.grid.voxel_size);
    put(out, 72, h.fps);
    put(out, 80, std::uint32_t(h.codec));
    put(out, 84, std::int32_t(h.brick));
    put(out, 88, std::int32_t(h.frames_per_group));
    put(out, 96, h.tolerance);
    put(out, 104, h.max_speed);
    put(out, 112, h.max_rel_error);
    put(out, 120, h.rms_rel_error);
    put(out, 128, h.unit_count);
    for (int s = 0; s < section_count; ++s) {
        const std::size_t o = 136 + 24 * std::size_t(s);
        put(out, o, h.sections[s].offset);
        put(out, o + 8, h.sections[s].size);
        put(out, o + 16, h.sections[s].checksum);
    }
    put(out, header_bytes - 4, checksum(out, header_bytes - 4));
}

void write_unit_entry(const UnitEntry& e, std::uint8_t out[unit_entry_bytes]) {
    put(out, 0, e.offset);
    put(out, 8, e.size);
    put(out, 12, e.checksum);
    put(out, 16, std::uint32_t(e.mode));
    put(out, 20, e.abs_bound);
}

UnitEntry read_unit_entry(const std::uint8_t* p) {
    UnitEntry e;
    e.offset = get<std::uint64_t>(p, 0);
    e.size = get<std::uint32_t>(p, 8);
    e.checksum = get<std::uint32_t>(p, 12);
    e.mode = UnitMode(get<std::uint32_t>(p, 16));
    e.abs_bound = get<float>(p, 20);
    return e;
}

AssetHeader parse_asset(const std::uint8_t* data, std::size_t size, bool check_units, const std::string& what) {
    auto fail = [&](const std::string& section, const std::string& problem) -> Error {
        return Error(what + ": " + section + ": " + problem);
    };
    if (data == nullptr && size > 0) throw fail("header", "no data (null pointer)");
    if (size < header_bytes)
        throw fail("header", "truncated: " + std::to_string(size) + " bytes, a header needs " +
                                 std::to_string(header_bytes));
    if (std::memcmp(data, asset::magic, 8) != 0) throw fail("header", "wrong magic, not a loopfield .lfld asset");
    AssetHeader h;
    h.major = get<std::uint16_t>(data, 8);
    h.minor = get<std::uint16_t>(data, 10);
    if (h.major > asset::format_major)
        throw fail("header", "format version " + std::to_string(h.major) + "." + std::to_string(h.minor) +
                                 " is newer than this reader (" + std::to_string(asset::format_major) +
                                 ".x); upgrade loopfield");
    if (h.major < 1) throw fail("header", "format version " + std::to_string(h.major) + " is not a released version");
    if (get<std::uint32_t>(data, 12) != header_bytes)
        throw fail("header", "header size is " + std::to_string(get<std::uint32_t>(data, 12)) + ", expected " +
                                 std::to_string(header_bytes));
    if (checksum(data, header_bytes - 4) != get<std::uint32_t>(data, header_bytes - 4))
        throw fail("header", "checksum mismatch (corrupt header)");
    h.file_bytes = get<std::uint64_t>(data, 16);
    if (h.file_bytes > size)
        throw fail("file", "truncated: " + std::to_string(size) + " bytes, the header says " +
                               std::to_string(h.file_bytes));
    if (h.file_bytes < size)
        throw fail("file", std::to_string(size) + " bytes, the header says " + std::to_string(h.file_bytes) +
                               " (trailing data)");
    for (int a = 0; a < 3; ++a) h.grid.dims[a] = get<std::int32_t>(data, 24 + 4 * std::size_t(a));
    h.frame_count = get<std::int32_t>(data, 36);
    for (int a = 0; a < 3; ++a) h.grid.origin[a] = get<double>(data, 40 + 8 * std::size_t(a));
    h.grid.voxel_size = get<double>(data, 64);
    h.fps = get<double>(data, 72);
    const std::uint32_t codec = get<std::uint32_t>(data, 80);
    h.brick = get<std::int32_t>(data, 84);
    h.frames_per_group = get<std::int32_t>(data, 88);
    h.tolerance = get<double>(data, 96);
    h.max_speed = get<double>(data, 104);
    h.max_rel_error = get<double>(data, 112);
    h.rms_rel_error = get<double>(data, 120);
    h.unit_count = get<std::uint64_t>(data, 128);
    for (int s = 0; s < section_count; ++s) {
        const std::size_t o = 136 + 24 * std::size_t(s);
        h.sections[s] = {get<std::uint64_t>(data, o), get<std::uint64_t>(data, o + 8), get<std::uint32_t>(data, o + 16)};
    }
    try {
        h.grid.validate();
    } catch (const Error& e) {
        throw fail("header", e.what());
    }
    if (h.frame_count < 1) throw fail("header", "K (frame count) is " + std::to_string(h.frame_count) + ", must be >= 1");
    if (!(std::isfinite(h.fps) && h.fps > 0.0)) throw fail("header", "frame rate is " + num(h.fps) + ", must be > 0");
    if (codec > std::uint32_t(Codec::pred)) throw fail("header", "unknown codec value " + std::to_string(codec));
    h.codec = Codec(codec);
    if (h.brick < 4 || h.brick > 64 || (h.brick & (h.brick - 1)) != 0)
        throw fail("header", "brick is " + std::to_string(h.brick) + ", must be a power of two in [4, 64]");
    if (h.frames_per_group < 1 || h.frames_per_group > 64)
        throw fail("header", "frames per group is " + std::to_string(h.frames_per_group) + ", must be in [1, 64]");
    for (double v : {h.tolerance, h.max_speed, h.max_rel_error, h.rms_rel_error})
        if (!(std::isfinite(v) && v >= 0.0)) throw fail("header", "an error figure is " + num(v) + ", must be >= 0");

    const UnitLayout layout = make_layout(h.grid, h.frame_count, h.brick, h.frames_per_group);
    if (h.unit_count != layout.unit_count())
        throw fail("unit table", "holds " + std::to_string(h.unit_count) + " units, but the grid (" + describe(h.grid) +
                                     "), K = " + std::to_string(h.frame_count) + ", brick " + std::to_string(h.brick) +
                                     " and groups of " + std::to_string(h.frames_per_group) + " need " +
                                     std::to_string(layout.unit_count()));

    std::uint64_t previous_end = header_bytes;
    for (int s = 0; s < section_count; ++s) {
        const SectionEntry& e = h.sections[s];
        const std::string name = section_names[s];
        if (e.offset % asset::alignment != 0) throw fail(name, "offset " + std::to_string(e.offset) + " is not 8-byte aligned");
        if (e.offset < previous_end || e.offset > size)
            throw fail(name, "offset " + std::to_string(e.offset) + " is out of range [" + std::to_string(previous_end) +
                                 ", " + std::to_string(size) + "]");
        if (e.size > size - e.offset)
            throw fail(name, "size " + std::to_string(e.size) + " at offset " + std::to_string(e.offset) +
                                 " runs past the end of the file (" + std::to_string(size) + " bytes)");
        previous_end = e.offset + e.size;
    }
    // Alignment padding after each section must be zero, so that no byte of the file goes unchecked.
    for (int s = 0; s < section_count; ++s) {
        const std::uint64_t end = h.sections[s].offset + h.sections[s].size;
        const std::uint64_t next = s + 1 < section_count ? h.sections[s + 1].offset : size;
        for (std::uint64_t i = end; i < next; ++i)
            if (data[i] != 0) throw fail(section_names[s], "padding after the section is not zero (corrupt data)");
    }
    const SectionEntry& table = h.sections[section_units];
    if (h.unit_count > table.size / unit_entry_bytes || table.size != h.unit_count * unit_entry_bytes)
        throw fail("unit table", "is " + std::to_string(table.size) + " bytes, " + std::to_string(h.unit_count) +
                                     " units need " + std::to_string(h.unit_count * unit_entry_bytes));
    for (int s = 0; s < section_payload; ++s)
        if (checksum(data + h.sections[s].offset, h.sections[s].size) != h.sections[s].checksum)
            throw fail(section_names[s], "checksum mismatch (corrupt data)");

    const SectionEntry& payload = h.sections[section_payload];
    std::uint64_t expected_offset = 0;
    for (std::size_t u = 0; u < h.unit_count; ++u) {
        const UnitEntry e = read_unit_entry(data + table.offset + u * unit_entry_bytes);
        const std::size_t brick = u % layout.brick_count();
        const int group = int(u / layout.brick_count());
        const UnitShape shape = layout.shape(brick, group);
        const std::string name = "unit " + std::to_string(u) + " (brick " + std::to_string(brick) + ", group " +
                                 std::to_string(group) + ")";
        if (std::uint32_t(e.mode) >= unit_mode_count)
            throw fail("unit table", name + " has unknown mode " + std::to_string(std::uint32_t(e.mode)));
        if (frame_streams(e.mode) && h.codec != Codec::pred)
            throw fail("unit table", name + " has mode " + std::to_string(std::uint32_t(e.mode)) +
                                         " (frame streams), which only codec pred uses");
        if (e.offset != expected_offset)
            throw fail("unit table", name + " starts at payload offset " + std::to_string(e.offset) + ", expected " +
                                         std::to_string(expected_offset) + " (units must tile the payload)");
        if (e.size > payload.size - e.offset)
            throw fail("unit table", name + " of " + std::to_string(e.size) + " bytes runs past the payload (" +
                                         std::to_string(payload.size) + " bytes)");
        std::size_t expected_size = 0;  // 0: variable
        if (e.mode == UnitMode::constant)
            expected_size = 12;
        else if (e.mode == UnitMode::exact || h.codec == Codec::raw)
            expected_size = shape.values() * 4;
        else if (h.codec == Codec::half)
            expected_size = shape.values() * 2;
        if (expected_size != 0 ? e.size != expected_size : e.size > max_payload_bytes(shape))
            throw fail("unit table", name + " has " + std::to_string(e.size) + " bytes, which its mode and brick (" +
                                         std::to_string(shape.nx) + " x " + std::to_string(shape.ny) + " x " +
                                         std::to_string(shape.nz) + " x " + std::to_string(shape.nt) + ") do not allow");
        if (!(std::isfinite(e.abs_bound) && e.abs_bound >= 0.0f))
            throw fail("unit table", name + " has bound " + num(e.abs_bound));
        if (check_units && checksum(data + payload.offset + e.offset, e.size) != e.checksum)
            throw fail("payload", name + ": checksum mismatch (corrupt data)");
        expected_offset = e.offset + e.size;
    }
    if (expected_offset != payload.size)
        throw fail("payload", "is " + std::to_string(payload.size) + " bytes, the units cover " +
                                  std::to_string(expected_offset));

    const SectionEntry& prov = h.sections[section_provenance];
    const auto* text = reinterpret_cast<const char*>(data + prov.offset);
    std::size_t length = std::size_t(prov.size);
    while (length > 0 && text[length - 1] == '\0') --length;  // alignment padding
    const nlohmann::json j = nlohmann::json::parse(text, text + length, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw fail("provenance", "is not a JSON object");
    return h;
}

std::vector<std::uint8_t> build_asset(AssetHeader h, const std::vector<UnitEntry>& units, const std::string& provenance,
                                      const std::vector<std::uint8_t>& payload) {
    h.major = asset::format_major;
    h.minor = asset::format_minor;
    h.unit_count = units.size();
    h.sections[section_units] = {header_bytes, units.size() * unit_entry_bytes, 0};
    h.sections[section_provenance] = {align_up(h.sections[0].offset + h.sections[0].size), provenance.size(), 0};
    h.sections[section_payload] = {align_up(h.sections[1].offset + h.sections[1].size), payload.size(), 0};
    // The payload section is the last one: the file ends where it ends.
    h.file_bytes = h.sections[2].offset + h.sections[2].size;
    std::vector<std::uint8_t> image(std::size_t(h.file_bytes), 0);
    for (std::size_t u = 0; u < units.size(); ++u)
        write_unit_entry(units[u], image.data() + header_bytes + u * unit_entry_bytes);
    std::memcpy(image.data() + h.sections[1].offset, provenance.data(), provenance.size());
    if (!payload.empty()) std::memcpy(image.data() + h.sections[2].offset, payload.data(), payload.size());
    for (int s = 0; s < section_payload; ++s)
        h.sections[s].checksum = checksum(image.data() + h.sections[s].offset, std::size_t(h.sections[s].size));
    // The payload is covered unit by unit (each unit's checksum is in the table); its
    // section checksum is the CRC of the whole payload, checked by validate() only.
    h.sections[section_payload].checksum = checksum(payload.data(), payload.size());
    write_header(h, image.data());
    return image;
}

}  // namespace detail

asset::FormatVersion asset::validate(const void* data, std::size_t size, bool check_units, const char* what) {
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    const detail::AssetHeader h = detail::parse_asset(bytes, size, check_units, what ? what : "asset");
    if (check_units) {
        const detail::SectionEntry& p = h.sections[detail::section_payload];
        if (detail::checksum(bytes + p.offset, std::size_t(p.size)) != p.checksum)
            throw Error(std::string(what ? what : "asset") + ": payload: checksum mismatch (corrupt data)");
    }
    return {h.major, h.minor};
}

}  // namespace loopfield
