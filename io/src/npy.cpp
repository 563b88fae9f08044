#include "loopfield/io/npy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <cctype>
#include <sstream>
#include <vector>

#include "loopfield/error.hpp"
#include "io_util.hpp"
#include "loopfield/atomic_file.hpp"
#include "npy_header.hpp"

namespace loopfield::io {
using detail::fail;
using detail::NpyHeader;
using detail::shape_text;
namespace {

constexpr char kMagic[] = "\x93NUMPY";

// Where the value of 'key' starts in the header dict (after the colon and spaces), or npos.
// Scanned by hand: std::regex recurses once per character matched, and a long header overflowed
// the stack.
std::size_t value_of(const std::string& header, const char* key) {
    const std::size_t at = header.find(key);
    if (at == std::string::npos) return at;
    std::size_t i = at + std::strlen(key);
    while (i < header.size() && std::isspace(static_cast<unsigned char>(header[i]))) ++i;
    if (i == header.size() || header[i] != ':') return std::string::npos;
    ++i;
    while (i < header.size() && std::isspace(static_cast<unsigned char>(header[i]))) ++i;
    return i;
}

// Parses the header dict, e.g. {'descr': '<f4', 'fortran_order': False, 'shape': (60, 100, 50, 50, 3), }
void parse_header(const std::string& path, const std::string& header, NpyHeader& parsed) {
    std::size_t i = value_of(header, "'descr'");
    const std::size_t descr_end = i == std::string::npos || header[i] != '\'' ? i : header.find('\'', i + 1);
    if (i == std::string::npos || descr_end == std::string::npos || header[i] != '\'')
        fail(path, "npy header has no 'descr'");
    parsed.descr = header.substr(i + 1, descr_end - i - 1);
    i = value_of(header, "'fortran_order'");
    if (i == std::string::npos || (header.compare(i, 4, "True") != 0 && header.compare(i, 5, "False") != 0))
        fail(path, "npy header has no 'fortran_order'");
    if (header.compare(i, 4, "True") == 0) fail(path, "Fortran-order arrays are not supported; save a C-order array");
    i = value_of(header, "'shape'");
    const std::size_t shape_end = i == std::string::npos || header[i] != '(' ? std::string::npos : header.find(')', i);
    if (shape_end == std::string::npos) fail(path, "npy header has no 'shape'");
    std::vector<std::int64_t>& shape = parsed.shape;
    std::stringstream items(header.substr(i + 1, shape_end - i - 1));
    for (std::string item; std::getline(items, item, ',');) {
        if (item.find_first_not_of(" \t") == std::string::npos) continue;
        try {
            std::size_t used = 0;
            shape.push_back(std::stoll(item, &used));
            if (item.find_first_not_of(" \t", used) != std::string::npos) throw std::invalid_argument(item);
        } catch (const std::exception&) {
            fail(path, "npy shape entry '" + item.substr(0, 40) + "' is not an integer");
        }
        if (shape.size() > 8) fail(path, "npy shape has more than 8 axes");
    }
}

/// a * b, or false when it would exceed `limit` (a, b, limit >= 0; no overflow on the way).
bool multiply_within(std::uint64_t a, std::uint64_t b, std::uint64_t limit, std::uint64_t& product) {
    if (a != 0 && b > limit / a) return false;
    product = a * b;
    return true;
}

}  // namespace

std::string detail::shape_text(const std::vector<std::int64_t>& shape) {
    std::string s = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
    return s + ")";
}

NpyHeader detail::read_npy_header(std::istream& in, const std::string& path) {
    NpyHeader parsed;
    in.seekg(0, std::ios::end);
    parsed.file_size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (!in || parsed.file_size < 0) fail(path, "cannot read (no file length)");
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
    const std::streamoff prefix_end = in.tellg();
    if (prefix_end < 0 || std::streamoff(header_len) > parsed.file_size - prefix_end)
        fail(path, "npy header is truncated: " + std::to_string(header_len) + " bytes claimed, the file has " +
                       std::to_string(parsed.file_size - std::max<std::streamoff>(prefix_end, 0)) + " after its prefix");
    std::string header(header_len, '\0');
    in.read(header.data(), header_len);
    if (!in) fail(path, "npy header is truncated");
    parse_header(path, header, parsed);
    parsed.data_begin = in.tellg();
    if (parsed.data_begin < 0) fail(path, "npy header is truncated");
    return parsed;
}

namespace {

// An open .npy of frames: its grid (the placement's origin and voxel size, the file's dims), frame
// count, and where its data starts. Every size the header claims is checked against the file's
// length, in overflow-checked arithmetic, before anything is allocated from it.
struct NpyLayout {
    Grid grid;
    int frames = 0;
    std::streamoff data_begin = 0;
};

NpyLayout read_layout(std::istream& in, const std::string& path, const Grid& placement) {
    const NpyHeader header = detail::read_npy_header(in, path);
    if (header.descr != "<f4")
        fail(path, "dtype '" + header.descr.substr(0, 40) + "' is not supported; expected little-endian float32 ('<f4')");
    const std::vector<std::int64_t>& shape = header.shape;
    if (shape.size() != 5 || shape[4] != 3) fail(path, "array shape " + shape_text(shape) + " is not (frames, nz, ny, nx, 3)");
    for (int a = 0; a < 4; ++a)
        if (shape[a] < 1 || shape[a] > (1 << 24)) fail(path, "array shape has an axis of " + std::to_string(shape[a]));
    // The payload's size, in checked arithmetic: a product that would not fit a file offset is
    // refused here, before anything (the grid's voxel count too) is computed from it.
    constexpr std::uint64_t max_bytes = std::min<std::uint64_t>(std::uint64_t(std::numeric_limits<std::streamoff>::max()),
                                                                std::numeric_limits<std::size_t>::max());
    std::uint64_t data_bytes = sizeof(float);
    for (int a = 4; a >= 0; --a)
        if (!multiply_within(data_bytes, std::uint64_t(shape[std::size_t(a)]), max_bytes, data_bytes))
            fail(path, "array shape " + shape_text(shape) + " is too large: its data would exceed " +
                           std::to_string(max_bytes) + " bytes");

    NpyLayout layout;
    layout.grid = placement;
    layout.grid.dims = {int(shape[3]), int(shape[2]), int(shape[1])};
    layout.frames = int(shape[0]);
    try {  // the placement's origin and voxel size, with the array's dims
        layout.grid.validate();
    } catch (const Error& e) {
        fail(path, e.what());
    }
    layout.data_begin = header.data_begin;
    if (std::uint64_t(header.file_size - layout.data_begin) != data_bytes)
        fail(path, "holds " + std::to_string(header.file_size - layout.data_begin) + " data bytes, shape needs " +
                       std::to_string(data_bytes));
    return layout;
}

void check_fps(const std::string& path, double fps) {
    if (!(std::isfinite(fps) && fps > 0.0)) fail(path, "frame rate " + std::to_string(fps) + " must be finite and > 0");
}

// Reads frame `index` (the stream positioned anywhere) and validates it.
void read_frame(std::istream& in, const std::string& path, const NpyLayout& layout, int index, Frame& frame) {
    const std::size_t voxels = layout.grid.voxel_count();
    frame.resize(voxels);
    in.seekg(layout.data_begin + std::streamoff(index) * std::streamoff(voxels * sizeof(glm::vec3)));
    in.read(reinterpret_cast<char*>(frame.data()), std::streamsize(voxels * sizeof(glm::vec3)));
    if (!in) fail(path, "truncated in frame " + std::to_string(index));
    validate_frame(layout.grid, frame, path + ": frame " + std::to_string(index));
}

}  // namespace

Sequence read_npy(const std::string& path, const Grid& placement, double fps) {
    check_fps(path, fps);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path + ": cannot open for reading: " + std::strerror(errno), errno);
    const NpyLayout layout = read_layout(in, path, placement);
    Sequence seq;
    seq.grid = layout.grid;
    seq.fps = fps;
    seq.frames.resize(std::size_t(layout.frames));
    for (int f = 0; f < layout.frames; ++f) read_frame(in, path, layout, f, seq.frames[std::size_t(f)]);
    return seq;
}

struct NpyFrameSource::Impl {
    std::string path;
    std::ifstream in;
    NpyLayout layout;
    double fps = 24.0;
};

NpyFrameSource::NpyFrameSource(const std::string& path, const Grid& placement, double fps) : impl_(new Impl) {
    check_fps(path, fps);
    impl_->path = path;
    impl_->fps = fps;
    impl_->in.open(path, std::ios::binary);
    if (!impl_->in) throw FileError(path + ": cannot open for reading: " + std::strerror(errno), errno);
    impl_->layout = read_layout(impl_->in, path, placement);
}

NpyFrameSource::~NpyFrameSource() = default;
const Grid& NpyFrameSource::grid() const { return impl_->layout.grid; }
double NpyFrameSource::fps() const { return impl_->fps; }
int NpyFrameSource::frame_count() const { return impl_->layout.frames; }

std::shared_ptr<const Frame> NpyFrameSource::load(int index) {
    if (index < 0 || index >= impl_->layout.frames)
        fail(impl_->path, "frame " + std::to_string(index) + " asked for, the file has " +
                              std::to_string(impl_->layout.frames));
    auto frame = std::make_shared<Frame>();
    read_frame(impl_->in, impl_->path, impl_->layout, index, *frame);
    return frame;
}

void detail::write_npy_float32(const std::string& path, const std::vector<std::int64_t>& shape,
                               const std::function<void(std::ostream&)>& write_data) {
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape_text(shape) + ", }";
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
        write_data(out);
    });
}

void write_npy_frames(const std::string& path, const Grid& grid, int frame_count, const FrameProducer& produce) {
    grid.validate();
    if (frame_count < 0) throw Error(path + ": frame count is negative");
    detail::write_npy_float32(path, {frame_count, grid.dims.z, grid.dims.y, grid.dims.x, 3}, [&](std::ostream& out) {
        int written = 0;
        produce([&](const Frame& frame) {
            if (written == frame_count)
                throw Error(path + ": more than the " + std::to_string(frame_count) + " frames its header states");
            if (frame.size() != grid.voxel_count())
                throw Error(path + ": frame " + std::to_string(written) + " does not match the grid");
            out.write(reinterpret_cast<const char*>(frame.data()), std::streamsize(frame.size() * sizeof(glm::vec3)));
            ++written;
        });
        if (written != frame_count)
            throw Error(path + ": " + std::to_string(written) + " frames written, its header states " +
                        std::to_string(frame_count));
    });
}

void write_npy(const std::string& path, const Sequence& seq) {
    write_npy_frames(path, seq.grid, int(seq.frames.size()), [&](const std::function<void(const Frame&)>& add) {
        for (const Frame& frame : seq.frames) add(frame);
    });
}

}  // namespace loopfield::io
