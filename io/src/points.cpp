#include "loopfield/io/points.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io_util.hpp"
#include "loopfield/error.hpp"
#include "npy_header.hpp"

namespace loopfield::io {
using detail::fail;

std::vector<glm::dvec3> parse_points(const std::string& text) {
    std::vector<glm::dvec3> points;
    std::istringstream items(text);
    for (std::string point; items >> point;) {
        glm::dvec3 p;
        char c1 = 0, c2 = 0;
        std::istringstream s(point);
        if (!(s >> p.x >> c1 >> p.y >> c2 >> p.z) || c1 != ',' || c2 != ',' || !s.eof())
            throw Error("point '" + point + "' is not x,y,z");
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
            throw Error("point '" + point + "' is not finite");
        points.push_back(p);
    }
    if (points.empty()) throw Error("no points (give \"x,y,z x,y,z ...\")");
    return points;
}

std::vector<glm::dvec3> read_points_npy(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path + ": cannot open for reading: " + std::strerror(errno), errno);
    const detail::NpyHeader header = detail::read_npy_header(in, path);
    if (header.descr != "<f4" && header.descr != "<f8")
        fail(path, "dtype '" + header.descr.substr(0, 40) +
                       "' is not supported; points are float32 ('<f4') or float64 ('<f8')");
    const std::size_t item = header.descr == "<f4" ? 4 : 8;
    const std::vector<std::int64_t>& shape = header.shape;
    const std::string shape_text = detail::shape_text(shape);
    if (shape.size() != 2 || shape[1] != 3 || shape[0] < 1)
        fail(path, "array shape " + shape_text + " is not (N, 3) with N >= 1: one x, y, z point per row");
    if (shape[0] > (std::int64_t(1) << 32)) fail(path, "array shape " + shape_text + " holds too many points");
    const std::size_t count = std::size_t(shape[0]);
    if (std::uint64_t(header.file_size - header.data_begin) != count * 3 * item)
        fail(path, "holds " + std::to_string(header.file_size - header.data_begin) + " data bytes, shape " +
                       shape_text + " needs " + std::to_string(count * 3 * item));
    std::vector<char> data(count * 3 * item);
    in.seekg(header.data_begin);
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
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 is three packed floats");
    detail::write_npy_float32(path, {std::int64_t(values.size()), 3}, [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(glm::vec3)));
    });
}

}  // namespace loopfield::io
