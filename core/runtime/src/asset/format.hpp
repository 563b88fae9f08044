// The .lfld byte layout (docs/format.md is the reference; keep the two in step).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "../codec/unit_codec.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::detail {

inline constexpr std::size_t header_bytes = 256;
inline constexpr std::size_t unit_entry_bytes = 24;
inline constexpr int section_count = 3;
enum Section { section_units = 0, section_provenance = 1, section_payload = 2 };
inline const char* const section_names[section_count] = {"unit table", "provenance", "payload"};

struct SectionEntry {
    std::uint64_t offset = 0, size = 0;
    std::uint32_t checksum = 0;
};

/// The header's fields, in the order and at the offsets of docs/format.md.
struct AssetHeader {
    std::uint16_t major = 0, minor = 0;
    std::uint64_t file_bytes = 0;
    Grid grid;
    int frame_count = 0;
    double fps = 0.0;
    Codec codec = Codec::raw;
    int brick = 0, frames_per_group = 0;
    double tolerance = 0.0, max_speed = 0.0, max_rel_error = 0.0, rms_rel_error = 0.0;
    std::uint64_t unit_count = 0;
    SectionEntry sections[section_count];
};

struct UnitEntry {
    std::uint64_t offset = 0;  // from the payload section's start
    std::uint32_t size = 0, checksum = 0;
    UnitMode mode = UnitMode::coded;
    float abs_bound = 0.0f;  // per-component bound the unit was coded with
};

/// Derived layout of a field: bricks and groups.
struct UnitLayout {
    int brick = 16, frames_per_group = 8, frame_count = 1;
    glm::ivec3 dims{1, 1, 1};
    glm::ivec3 bricks{1, 1, 1};
    int groups = 1;
    std::size_t brick_count() const { return std::size_t(bricks.x) * std::size_t(bricks.y) * std::size_t(bricks.z); }
    std::size_t unit_count() const { return brick_count() * std::size_t(groups); }
    glm::ivec3 brick_coords(std::size_t b) const {
        return {int(b % std::size_t(bricks.x)), int((b / std::size_t(bricks.x)) % std::size_t(bricks.y)),
                int(b / (std::size_t(bricks.x) * std::size_t(bricks.y)))};
    }
    UnitShape shape(std::size_t b, int group) const {
        const glm::ivec3 c = brick_coords(b) * brick;
        return {std::min(brick, dims.x - c.x), std::min(brick, dims.y - c.y), std::min(brick, dims.z - c.z),
                std::min(frames_per_group, frame_count - group * frames_per_group)};
    }
};
UnitLayout make_layout(const Grid& grid, int frame_count, int brick, int frames_per_group);

std::uint32_t checksum(const void* data, std::size_t size);

/// Serialises the header (with its own checksum in the last 4 bytes).
void write_header(const AssetHeader& h, std::uint8_t out[header_bytes]);
void write_unit_entry(const UnitEntry& e, std::uint8_t out[unit_entry_bytes]);
UnitEntry read_unit_entry(const std::uint8_t* p);

/// Validates an image in place and returns its header; see asset::validate.
AssetHeader parse_asset(const std::uint8_t* data, std::size_t size, bool check_units, const std::string& what);

/// Assembles an asset image: header, unit table, provenance, payload (all 8-byte aligned).
std::vector<std::uint8_t> build_asset(AssetHeader header, const std::vector<UnitEntry>& units,
                                      const std::string& provenance, const std::vector<std::uint8_t>& payload);

}  // namespace loopfield::detail
