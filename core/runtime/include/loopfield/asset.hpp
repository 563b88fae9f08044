// loopfield — the .lfld asset: the on-disk (and in-memory) image of a Field.
//
// The byte layout is documented in docs/format.md, the one place it is
// described. The format version is separate from the library version: a
// reader accepts any minor version of its major version and refuses a newer
// major version. Field::open / Field::from_memory / Field::save (field.hpp)
// are the usual entry points; this header gives the constants and an in-place
// validator for tools that receive raw bytes.
#pragma once

#include <cstddef>
#include <cstdint>

namespace loopfield::asset {

/// "LFLD", CR LF, SUB, LF: catches text-mode transfers and truncated copies.
inline constexpr unsigned char magic[8] = {'L', 'F', 'L', 'D', '\r', '\n', 0x1a, '\n'};
inline constexpr std::uint16_t format_major = 1;
inline constexpr std::uint16_t format_minor = 3;
/// Every section starts at a multiple of this, so a mapped file can be read in place.
inline constexpr std::size_t alignment = 8;

/// The format version an image was written with.
struct FormatVersion {
    std::uint16_t major = 0, minor = 0;
};

/// Checks an asset image in place: magic, version, sizes, every section's checksum,
/// the unit table against the grid, K and brick layout and, when `check_units`,
/// every unit payload's checksum. Throws loopfield::Error naming the section and
/// the problem. Allocates nothing sized by the data. `what` names the source in
/// messages (a file path, "buffer"). Returns the image's format version.
FormatVersion validate(const void* data, std::size_t size, bool check_units = true, const char* what = "asset");

}  // namespace loopfield::asset
