#include "exr_check.hpp"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <vector>

#include "io_util.hpp"

namespace loopfield::io::detail {
namespace {

// The largest chunk of lines read: 8 MiB. OpenEXR allocates buffers of up to 16 x a chunk when it
// opens a file (a 1-line chunk of 64 MB of half pixels made it ask for 1 GB); a 512^3 float atlas
// in PIZ's chunks of 32 lines is 4.5 MB.
constexpr std::uint64_t kLargestChunk = std::uint64_t(1) << 23;

// EXR version field flags.
constexpr std::uint32_t kTiled = 0x200, kLongNames = 0x400, kDeep = 0x800, kMultipart = 0x1000;

// OpenEXR reads a known fixed-size attribute at its type's size whatever the header says, so a
// size that differs puts its parse out of step with the file (and the next "attribute" anywhere).
int fixed_size(const std::string& type) {
    static const std::pair<const char*, int> sizes[] = {
        {"box2i", 16}, {"box2f", 16}, {"chromaticities", 32}, {"compression", 1}, {"double", 8},
        {"envmap", 1}, {"float", 4}, {"int", 4}, {"keycode", 28}, {"lineOrder", 1}, {"m33f", 36},
        {"m33d", 72}, {"m44f", 64}, {"m44d", 128}, {"rational", 8}, {"tiledesc", 9}, {"timecode", 8},
        {"v2i", 8}, {"v2f", 8}, {"v2d", 16}, {"v3i", 12}, {"v3f", 12}, {"v3d", 24}, {"deepImageState", 1}};
    for (const auto& [name, bytes] : sizes)
        if (type == name) return bytes;
    return 0;
}

// Scanlines per chunk of each compression (ImfCompression.h order).
int lines_per_chunk(std::uint8_t compression) {
    static const int lines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};  // none rle zips zip piz pxr24 b44 b44a dwaa dwab
    return compression < sizeof lines / sizeof lines[0] ? lines[compression] : 0;
}

}  // namespace

void check_exr_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return;  // OpenEXR says why, as it did
    in.seekg(0, std::ios::end);
    const std::uint64_t size = std::uint64_t(in.tellg());
    in.seekg(0);
    std::uint64_t at = 0;
    auto bad = [&](const std::string& what) {
        fail(path, "is not a readable EXR file: " + what + " (at byte " + std::to_string(at) + " of " +
                       std::to_string(size) + ")");
    };
    auto read = [&](void* out, std::uint64_t n, const std::string& what) {
        if (n > size - at) bad(what + " needs " + std::to_string(n) + " bytes, the file holds " + std::to_string(size - at) + " more");
        in.read(static_cast<char*>(out), std::streamsize(n));
        if (!in) bad(what + " could not be read");
        at += n;
    };
    auto text = [&](std::size_t longest, const std::string& what) {
        std::string s;
        for (;;) {
            char c;
            read(&c, 1, what);
            if (c == '\0') return s;
            if (s.size() == longest) bad(what + " is longer than " + std::to_string(longest) + " characters");
            s += c;
        }
    };
    unsigned char magic[4] = {};
    if (size < 8) return;
    read(magic, 4, "the magic number");
    if (magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 || magic[3] != 0x01) return;
    std::uint32_t version = 0;
    read(&version, 4, "the version");
    if (version & kTiled) fail(path, "is a tiled EXR; a frame atlas is one scanline image");
    if (version & (kDeep | kMultipart)) fail(path, "is a deep or multi-part EXR; a frame is one scanline part");
    const std::size_t longest = version & kLongNames ? 255 : 31;
    std::int32_t window[4] = {0, 0, -1, -1};
    bool have_window = false;
    std::uint8_t compression = 0;
    std::uint64_t pixel_bytes = 0;  // of every channel
    for (;;) {
        const std::string name = text(longest, "an attribute's name");
        if (name.empty()) break;  // the header's end
        const std::string type = text(longest, "attribute '" + name + "''s type");
        std::int32_t bytes = 0;
        read(&bytes, 4, "attribute '" + name + "''s size");
        if (bytes < 0 || std::uint64_t(bytes) > size - at)
            bad("attribute '" + name + "' (" + type + ") claims " + std::to_string(bytes) + " bytes, the file holds " +
                std::to_string(size - at) + " more");
        const std::string what = "attribute '" + name + "' (" + type + ")";
        if (const int fixed = fixed_size(type); fixed && bytes != fixed)
            bad(what + " is " + std::to_string(bytes) + " bytes, not the " + std::to_string(fixed) + " of its type");
        const std::uint64_t end = at + std::uint64_t(bytes);
        if (name == "dataWindow" && type == "box2i") {
            read(window, 16, "the data window");
            have_window = true;
        } else if (name == "compression" && type == "compression") {
            read(&compression, 1, "the compression");
        } else if (type == "chlist") {
            // Channels until an empty name: each a name, a pixel type, linearity, 3 reserved bytes and
            // two samplings; OpenEXR reads them to that end, not to the size.
            for (;;) {
                if (text(255, what + "'s channel name").empty()) break;
                std::int32_t channel[4] = {0, 0, 0, 0};  // pixel type, linearity and reserved, x and y sampling
                read(channel, 16, what + "'s channel");
                pixel_bytes += channel[0] == 1 ? 2 : 4;  // half, else uint or float
                if (at > end) break;
            }
            if (at != end) bad(what + " ends at byte " + std::to_string(at) + ", not where its size says");
        } else if (type == "preview") {
            // Width and height, then 4 bytes a pixel, allocated from the two.
            std::uint32_t wh[2] = {0, 0};
            read(wh, 8, what + "'s size");
            if (std::uint64_t(wh[0]) * wh[1] * 4 + 8 != std::uint64_t(bytes))
                bad(what + " of " + std::to_string(wh[0]) + " x " + std::to_string(wh[1]) + " pixels is not its " +
                    std::to_string(bytes) + " bytes");
        } else if (type == "stringvector") {
            while (at < end) {
                std::int32_t length = 0;
                read(&length, 4, what + "'s string length");
                if (length < 0 || std::uint64_t(length) > end - std::min(at, end))
                    bad(what + " holds a string of " + std::to_string(length) + " bytes past its end");
                in.seekg(length, std::ios::cur);
                at += std::uint64_t(length);
            }
        }
        if (at > end) bad(what + " runs past its " + std::to_string(bytes) + " bytes");
        in.seekg(std::streamoff(end), std::ios::beg);
        at = end;
    }
    if (!have_window) bad("the header has no data window");
    const std::int64_t width = std::int64_t(window[2]) - window[0] + 1, height = std::int64_t(window[3]) - window[1] + 1;
    if (width < 1 || height < 1)
        bad("the data window (" + std::to_string(window[0]) + ", " + std::to_string(window[1]) + ") .. (" +
            std::to_string(window[2]) + ", " + std::to_string(window[3]) + ") is empty");
    const int lines = lines_per_chunk(compression);
    if (lines == 0) bad("compression " + std::to_string(int(compression)) + " is not one OpenEXR knows");
    // OpenEXR decodes a chunk of lines at a time into buffers it allocates when it opens the file.
    const std::uint64_t chunk_bytes = std::uint64_t(width) * pixel_bytes * std::uint64_t(lines);
    if (chunk_bytes > kLargestChunk)
        bad("a chunk of " + std::to_string(lines) + " lines of " + std::to_string(width) + " pixels of " +
            std::to_string(pixel_bytes) + " bytes decodes to " + std::to_string(chunk_bytes) + " bytes, more than " +
            std::to_string(kLargestChunk) + " (8 MiB)");
    // The chunk table: one 8-byte offset for each chunk of lines, which must be in the file.
    const std::uint64_t chunks = std::uint64_t((height + lines - 1) / lines);
    if (chunks > (size - at) / 8)
        bad("its " + std::to_string(height) + " lines in chunks of " + std::to_string(lines) + " need a table of " +
            std::to_string(chunks) + " offsets, more than the file holds");
}

}  // namespace loopfield::io::detail
