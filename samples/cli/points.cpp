#include "points.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "commands.hpp"
#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"

namespace loopfield::cli {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw Error(path + ": " + what); }

// The value after 'key': in the header dict, spaces skipped; npos when absent.
std::size_t value_of(const std::string& header, const std::string& key) {
    std::size_t i = header.find("'" + key + "'");
    if (i == std::string::npos) return i;
    i += key.size() + 2;
    while (i < header.size() && header[i] == ' ') ++i;
    if (i == header.size() || header[i] != ':') return std::string::npos;
    ++i;
    while (i < header.size() && header[i] == ' ') ++i;
    return i;
}

}  // namespace

std::vector<glm::dvec3> parse_points(const std::string& option, const std::string& text) {
    std::vector<glm::dvec3> points;
    std::istringstream items(text);
    for (std::string point; items >> point;) {
        glm::dvec3 p;
        char c1 = 0, c2 = 0;
        std::istringstream s(point);
        if (!(s >> p.x >> c1 >> p.y >> c2 >> p.z) || c1 != ',' || c2 != ',' || !s.eof())
            throw UsageError(option + ": point '" + point + "' is not x,y,z");
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
            throw UsageError(option + ": point '" + point + "' is not finite");
        points.push_back(p);
    }
    if (points.empty()) throw UsageError(option + ": no points (give \"x,y,z x,y,z ...\")");
    return points;
}

std::vector<glm::dvec3> read_points_npy(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open for reading");
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0);
    char prefix[8] = {};
    in.read(prefix, 8);
    if (!in || std::memcmp(prefix, "\x93NUMPY", 6) != 0) fail(path, "not a NumPy .npy file (bad magic)");
    std::uint32_t header_len = 0;
    unsigned char b[4] = {};
    if (prefix[6] == 1) {
        in.read(reinterpret_cast<char*>(b), 2);
        header_len = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8;
    } else if (prefix[6] == 2 || prefix[6] == 3) {
        in.read(reinterpret_cast<char*>(b), 4);
        header_len = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
    } else {
        fail(path, "npy format version " + std::to_string(int(prefix[6])) + " is not supported (1 to 3 are)");
    }
    if (!in || header_len > (1u << 16)) fail(path, "npy header is truncated or implausibly long");
    std::string header(header_len, '\0');
    in.read(header.data(), header_len);
    if (!in) fail(path, "npy header is truncated");

    std::size_t i = value_of(header, "descr");
    const std::size_t descr_end = i == std::string::npos || header[i] != '\'' ? std::string::npos : header.find('\'', i + 1);
    if (descr_end == std::string::npos) fail(path, "npy header has no 'descr'");
    const std::string descr = header.substr(i + 1, descr_end - i - 1);
    if (descr != "<f4" && descr != "<f8")
        fail(path, "dtype '" + descr.substr(0, 40) + "' is not supported; points are float32 ('<f4') or float64 ('<f8')");
    const std::size_t item = descr == "<f4" ? 4 : 8;
    i = value_of(header, "fortran_order");
    if (i == std::string::npos) fail(path, "npy header has no 'fortran_order'");
    if (header.compare(i, 4, "True") == 0) fail(path, "Fortran-order arrays are not supported; save a C-order array");
    i = value_of(header, "shape");
    const std::size_t shape_end = i == std::string::npos || header[i] != '(' ? std::string::npos : header.find(')', i);
    if (shape_end == std::string::npos) fail(path, "npy header has no 'shape'");
    const std::string shape_text = header.substr(i, shape_end - i + 1);
    std::vector<long long> shape;
    std::stringstream items(header.substr(i + 1, shape_end - i - 1));
    for (std::string entry; std::getline(items, entry, ',');) {
        if (entry.find_first_not_of(" ") == std::string::npos) continue;
        try {
            shape.push_back(std::stoll(entry));
        } catch (const std::exception&) {
            fail(path, "npy shape " + shape_text.substr(0, 60) + " is not a list of integers");
        }
    }
    if (shape.size() != 2 || shape[1] != 3 || shape[0] < 1)
        fail(path, "array shape " + shape_text.substr(0, 60) + " is not (N, 3) with N >= 1: one x, y, z point per row");
    if (shape[0] > (1LL << 32)) fail(path, "array shape " + shape_text + " holds too many points");
    const std::size_t count = std::size_t(shape[0]);
    const std::streamoff data_begin = in.tellg();
    if (std::uint64_t(size - data_begin) != count * 3 * item)
        fail(path, "holds " + std::to_string(size - data_begin) + " data bytes, shape " + shape_text + " needs " +
                       std::to_string(count * 3 * item));
    std::vector<char> data(count * 3 * item);
    in.read(data.data(), std::streamsize(data.size()));
    if (!in) fail(path, "cannot read its data");
    std::vector<glm::dvec3> points(count);
    for (std::size_t p = 0; p < count; ++p) {
        for (int a = 0; a < 3; ++a) {
            const char* at = data.data() + (p * 3 + std::size_t(a)) * item;
            if (item == 4) {
                float f;
                std::memcpy(&f, at, 4);
                points[p][a] = f;
            } else {
                std::memcpy(&points[p][a], at, 8);
            }
        }
        if (!(std::isfinite(points[p].x) && std::isfinite(points[p].y) && std::isfinite(points[p].z)))
            fail(path, "point " + std::to_string(p) + " (row " + std::to_string(p) + ") is not finite");
    }
    return points;
}

void write_vectors_npy(const std::string& path, const std::vector<glm::vec3>& values) {
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(values.size()) + ", 3), }";
    // Version 1.0: magic (6), version (2), header length (2), then the header padded with spaces and
    // ended by a newline so the data starts at a multiple of 64 bytes.
    const std::size_t unpadded = 10 + header.size() + 1;
    header.append((64 - unpadded % 64) % 64, ' ');
    header += '\n';
    write_file_atomically(path, [&](std::ostream& out) {
        out.write("\x93NUMPY\x01\x00", 8);
        const unsigned char len[2] = {static_cast<unsigned char>(header.size() & 0xff),
                                      static_cast<unsigned char>(header.size() >> 8)};
        out.write(reinterpret_cast<const char*>(len), 2);
        out << header;
        static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 is three packed floats");
        out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(glm::vec3)));
    });
}

}  // namespace loopfield::cli
