#include "loopfield/io/engine_formats.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>


#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"
#include "io_util.hpp"

namespace loopfield::io {
using detail::dims_text;
using detail::fail;
namespace {

void check_box_frame(const std::string& path, const BoxFrame& f) {
    for (int a = 0; a < 3; ++a) {
        if (f.dims[a] < 1) fail(path, "size " + dims_text(f.dims) + " has an axis below 1");
        if (!std::isfinite(f.bounds_min[a]) || !std::isfinite(f.bounds_max[a]) || !(f.bounds_min[a] < f.bounds_max[a]))
            fail(path, "bounding box is empty, inverted or not finite on axis " + std::string(1, "xyz"[a]));
    }
    const double voxels = double(f.dims.x) * double(f.dims.y) * double(f.dims.z);
    if (double(f.frame.size()) != voxels)
        fail(path, "frame holds " + std::to_string(f.frame.size()) + " voxels, size " + dims_text(f.dims) + " needs " +
                       std::to_string(std::size_t(voxels)));
    Grid grid;  // only the dims matter: the message names the voxel (x, y, z) and the component
    grid.dims = f.dims;
    validate_frame(grid, f.frame, path);
}

std::string read_whole_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, std::string("cannot open for reading: ") + std::strerror(errno));
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) fail(path, "read failed");
    return bytes;
}

bool is_separator(char c) { return c == ',' || std::isspace(static_cast<unsigned char>(c)); }

// Comma/whitespace-separated tokens in [p, end).
std::size_t count_values(const char* p, const char* end) {
    std::size_t n = 0;
    for (bool in_token = false; p < end; ++p) {
        const bool separator = is_separator(*p);
        if (!separator && !in_token) ++n;
        in_token = !separator;
    }
    return n;
}

bool host_is_little_endian() {
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

// float32 <-> little-endian bytes, whatever the host's byte order.
void float_to_le(float v, char* out) {
    std::memcpy(out, &v, 4);
    if (!host_is_little_endian()) std::reverse(out, out + 4);
}
float float_from_le(const char* in) {
    char b[4];
    std::memcpy(b, in, 4);
    if (!host_is_little_endian()) std::reverse(b, b + 4);
    float v;
    std::memcpy(&v, b, 4);
    return v;
}

constexpr char kVfMagic[4] = {'V', 'F', '_', 'V'};
constexpr std::size_t kVfHeaderBytes = 10;

}  // namespace

void write_vf(const std::string& path, const glm::ivec3& dims, const Frame& frame) {
    for (int a = 0; a < 3; ++a)
        if (dims[a] < 1 || dims[a] > 65535)
            fail(path, "size " + dims_text(dims) + " does not fit .vf's uint16 sizes (1 to 65535 per axis)");
    check_box_frame(path, {dims, glm::dvec3(0.0), glm::dvec3(dims), frame});
    write_file_atomically(path, [&](std::ostream& out) {
        char header[kVfHeaderBytes];
        std::memcpy(header, kVfMagic, 4);
        for (int a = 0; a < 3; ++a) {
            header[4 + 2 * a] = char(dims[a] & 0xff);
            header[5 + 2 * a] = char((dims[a] >> 8) & 0xff);
        }
        out.write(header, kVfHeaderBytes);
        std::vector<char> bytes(frame.size() * 12);
        for (std::size_t i = 0; i < frame.size(); ++i)
            for (int c = 0; c < 3; ++c) float_to_le(frame[i][c], &bytes[12 * i + 4 * std::size_t(c)]);
        out.write(bytes.data(), std::streamsize(bytes.size()));
    });
}

BoxFrame read_vf(const std::string& path) {
    const std::string bytes = read_whole_file(path);
    if (bytes.size() < kVfHeaderBytes || std::memcmp(bytes.data(), kVfMagic, 4) != 0)
        fail(path, "not a Unity .vf vector field (expected the magic 'VF_V')");
    glm::ivec3 dims;
    for (int a = 0; a < 3; ++a)
        dims[a] = int(static_cast<unsigned char>(bytes[4 + 2 * a])) | int(static_cast<unsigned char>(bytes[5 + 2 * a])) << 8;
    if (dims.x < 1 || dims.y < 1 || dims.z < 1) fail(path, "size " + dims_text(dims) + " has an axis of 0");
    const std::size_t voxels = std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
    if (bytes.size() != kVfHeaderBytes + 12 * voxels)
        fail(path, "is " + std::to_string(bytes.size()) + " bytes; a " + dims_text(dims) + " .vf must be exactly " +
                       std::to_string(kVfHeaderBytes + 12 * voxels));
    BoxFrame f{dims, glm::dvec3(0.0), glm::dvec3(dims), Frame(voxels)};
    const char* p = bytes.data() + kVfHeaderBytes;
    for (std::size_t i = 0; i < voxels; ++i)
        for (int c = 0; c < 3; ++c) f.frame[i][c] = float_from_le(p + 12 * i + 4 * std::size_t(c));
    check_box_frame(path, f);
    return f;
}

void write_fga(const std::string& path, const BoxFrame& field) {
    check_box_frame(path, field);
    write_file_atomically(path, [&](std::ostream& out) {
        char line[128];
        std::snprintf(line, sizeof line, "%d,%d,%d,\n", field.dims.x, field.dims.y, field.dims.z);
        out << line;
        for (const glm::dvec3& b : {field.bounds_min, field.bounds_max}) {
            std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,\n", b.x, b.y, b.z);
            out << line;
        }
        // Every value ends with ',' (also at line ends): Unreal splits on commas only.
        std::string text;
        text.reserve(field.frame.size() * 40);
        for (const glm::vec3& v : field.frame) {
            const int n = std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,\n", double(v.x), double(v.y), double(v.z));
            text.append(line, std::size_t(n));
        }
        out << text;
    });
}

BoxFrame read_fga(const std::string& path) {
    const std::string text = read_whole_file(path);
    const char* p = text.c_str();
    const char* end = p + text.size();
    std::size_t index = 0;  // position of the value being read, for messages
    // Next comma/whitespace-separated token as a number; false at the end of the file.
    auto next = [&](double& value, const char* what) {
        while (p < end && is_separator(*p)) ++p;
        if (p == end) return false;
        char* stop = nullptr;
        errno = 0;
        value = index < 9 ? std::strtod(p, &stop) : double(std::strtof(p, &stop));
        if (stop == p || (stop < end && !is_separator(*stop))) {
            const char* e = p;
            while (e < end && !is_separator(*e)) ++e;
            fail(path, std::string(what) + " (value " + std::to_string(index + 1) + ") is not a number: '" +
                           std::string(p, std::size_t(std::min<std::ptrdiff_t>(e - p, 40))) + "'");
        }
        if (!std::isfinite(value)) fail(path, std::string(what) + " (value " + std::to_string(index + 1) + ") is not finite");
        p = stop;
        ++index;
        return true;
    };
    BoxFrame f;
    double v = 0;
    for (int a = 0; a < 3; ++a) {
        if (!next(v, "size")) fail(path, "ends before the three sizes X, Y, Z (not an .fga file?)");
        if (v != std::floor(v) || v < 1 || v > (1 << 20))
            fail(path, "size " + std::to_string(v) + " on axis " + std::string(1, "XYZ"[a]) + " is not a positive integer");
        f.dims[a] = int(v);
    }
    for (int a = 0; a < 6; ++a) {
        if (!next(v, "bounds")) fail(path, "ends before the bounding box (min x y z, max x y z)");
        (a < 3 ? f.bounds_min[a] : f.bounds_max[a - 3]) = v;
    }
    // Count the values the text holds before allocating for the declared size: a few bytes
    // declaring a huge grid are refused, not allocated (the count is bounded by the text's size).
    const std::size_t voxels = std::size_t(f.dims.x) * std::size_t(f.dims.y) * std::size_t(f.dims.z);
    const std::size_t held = count_values(p, end);
    if (held < voxels * 3)
        fail(path, "holds " + std::to_string(held) + " velocity values; size " + dims_text(f.dims) + " needs " +
                       std::to_string(voxels * 3));
    if (held > voxels * 3)
        fail(path, "holds more than the " + std::to_string(voxels * 3) + " velocity values that size " +
                       dims_text(f.dims) + " needs");
    f.frame.resize(voxels);
    for (std::size_t i = 0; i < voxels; ++i)
        for (int c = 0; c < 3; ++c) {
            next(v, "velocity");  // present: counted above
            f.frame[i][c] = float(v);
        }
    check_box_frame(path, f);
    return f;
}

}  // namespace loopfield::io
