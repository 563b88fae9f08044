#include "loopfield/io/npy.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include "loopfield/error.hpp"
#include "io_util.hpp"
#include "loopfield/atomic_file.hpp"

namespace loopfield::io {
using detail::fail;
namespace {

constexpr char kMagic[] = "\x93NUMPY";

// Parses the header dict, e.g. {'descr': '<f4', 'fortran_order': False, 'shape': (60, 100, 50, 50, 3), }
std::vector<std::int64_t> parse_header(const std::string& path, const std::string& header) {
    std::smatch m;
    if (!std::regex_search(header, m, std::regex(R"('descr'\s*:\s*'([^']*)')")))
        fail(path, "npy header has no 'descr'");
    const std::string descr = m[1];
    if (descr != "<f4")
        fail(path, "dtype '" + descr + "' is not supported; expected little-endian float32 ('<f4')");
    if (!std::regex_search(header, m, std::regex(R"('fortran_order'\s*:\s*(True|False))")))
        fail(path, "npy header has no 'fortran_order'");
    if (m[1] == "True") fail(path, "Fortran-order arrays are not supported; save a C-order array");
    if (!std::regex_search(header, m, std::regex(R"('shape'\s*:\s*\(([^)]*)\))")))
        fail(path, "npy header has no 'shape'");
    std::vector<std::int64_t> shape;
    std::stringstream items(m[1].str());
    for (std::string item; std::getline(items, item, ',');) {
        if (item.find_first_not_of(" \t") == std::string::npos) continue;
        try {
            std::size_t used = 0;
            shape.push_back(std::stoll(item, &used));
        } catch (const std::exception&) {
            fail(path, "npy shape entry '" + item + "' is not an integer");
        }
    }
    return shape;
}

}  // namespace

Sequence read_npy(const std::string& path, const Grid& placement, double fps) {
    if (!(std::isfinite(fps) && fps > 0.0)) fail(path, "frame rate " + std::to_string(fps) + " must be finite and > 0");
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open for reading");
    char magic[6] = {};
    unsigned char version[2] = {};
    in.read(magic, 6);
    in.read(reinterpret_cast<char*>(version), 2);
    if (!in || std::memcmp(magic, kMagic, 6) != 0) fail(path, "not a NumPy .npy file (bad magic)");
    std::uint32_t header_len = 0;
    if (version[0] == 1) {
        unsigned char b[2] = {};
        in.read(reinterpret_cast<char*>(b), 2);
        header_len = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8;
    } else if (version[0] == 2 || version[0] == 3) {
        unsigned char b[4] = {};
        in.read(reinterpret_cast<char*>(b), 4);
        header_len = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
    } else {
        fail(path, "npy format version " + std::to_string(version[0]) + "." + std::to_string(version[1]) +
                       " is not supported (1.0 to 3.0 are)");
    }
    if (!in || header_len > (1u << 20)) fail(path, "npy header is truncated or implausibly long");
    std::string header(header_len, '\0');
    in.read(header.data(), header_len);
    if (!in) fail(path, "npy header is truncated");

    const std::vector<std::int64_t> shape = parse_header(path, header);
    if (shape.size() != 5 || shape[4] != 3) {
        std::string s = "(";
        for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
        fail(path, "array shape " + s + ") is not (frames, nz, ny, nx, 3)");
    }
    for (int a = 0; a < 4; ++a)
        if (shape[a] < 1 || shape[a] > (1 << 24)) fail(path, "array shape has an axis of " + std::to_string(shape[a]));

    Sequence seq;
    seq.grid = placement;
    seq.grid.dims = {int(shape[3]), int(shape[2]), int(shape[1])};
    seq.fps = fps;
    try {  // the placement's origin and voxel size, with the array's dims
        seq.grid.validate();
    } catch (const Error& e) {
        fail(path, e.what());
    }
    const std::size_t voxels = seq.grid.voxel_count();

    // Check the payload's size against the file before allocating for it.
    const std::streamoff data_begin = in.tellg();
    in.seekg(0, std::ios::end);
    const std::streamoff file_size = in.tellg();
    const double expected = double(shape[0]) * double(voxels) * 12.0;
    if (double(file_size - data_begin) != expected)
        fail(path, "holds " + std::to_string(file_size - data_begin) + " data bytes, shape needs " +
                       std::to_string(std::int64_t(expected)));
    in.seekg(data_begin);

    seq.frames.resize(std::size_t(shape[0]));
    for (std::size_t f = 0; f < seq.frames.size(); ++f) {
        Frame& frame = seq.frames[f];
        frame.resize(voxels);
        in.read(reinterpret_cast<char*>(frame.data()), std::streamsize(voxels * sizeof(glm::vec3)));
        if (!in) fail(path, "truncated in frame " + std::to_string(f));
        validate_frame(seq.grid, frame, path + ": frame " + std::to_string(f));
    }
    return seq;
}

void write_npy(const std::string& path, const Sequence& seq) {
    seq.grid.validate();
    for (std::size_t f = 0; f < seq.frames.size(); ++f)
        if (seq.frames[f].size() != seq.grid.voxel_count())
            throw Error(path + ": frame " + std::to_string(f) + " does not match the grid");
    std::ostringstream dict;
    dict << "{'descr': '<f4', 'fortran_order': False, 'shape': (" << seq.frames.size() << ", " << seq.grid.dims.z
         << ", " << seq.grid.dims.y << ", " << seq.grid.dims.x << ", 3), }";
    std::string header = dict.str();
    // Pad with spaces so that the data starts on a 64-byte boundary, newline-terminated (NPY 1.0).
    const std::size_t unpadded = 6 + 2 + 2 + header.size() + 1;
    header.append((64 - unpadded % 64) % 64, ' ');
    header.push_back('\n');
    if (header.size() > 0xffff) throw Error(path + ": npy header too long");

    write_file_atomically(path, [&](std::ostream& out) {
        out.write(kMagic, 6);
        const unsigned char ver[4] = {1, 0, static_cast<unsigned char>(header.size() & 0xff),
                                      static_cast<unsigned char>(header.size() >> 8)};
        out.write(reinterpret_cast<const char*>(ver), 4);
        out.write(header.data(), std::streamsize(header.size()));
        for (const Frame& frame : seq.frames)
            out.write(reinterpret_cast<const char*>(frame.data()), std::streamsize(frame.size() * sizeof(glm::vec3)));
    });
}

}  // namespace loopfield::io
