#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "loopfield/io/npy.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {
std::string tmp(const std::string& name) { return std::string(LOOPFIELD_TEST_TMP) + "/" + name; }

void write_raw_npy(const std::string& path, const std::string& dict, std::size_t data_bytes, int major = 1) {
    std::string header = dict;
    const std::size_t prefix = major == 1 ? 10 : 12;
    header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
    header += '\n';
    std::ofstream out(path, std::ios::binary);
    out.write("\x93NUMPY", 6);
    out.put(char(major));
    out.put(0);
    const std::size_t n = header.size();
    out.put(char(n & 0xff));
    out.put(char(n >> 8));
    if (major != 1) {
        out.put(0);
        out.put(0);
    }
    out << header;
    out << std::string(data_bytes, '\0');
}
}  // namespace

TEST(Npy, RoundTripIsExact) {
    Sequence s;
    s.grid.dims = {3, 4, 5};
    s.fps = 30;
    for (int f = 0; f < 3; ++f) {
        Frame frame(s.grid.voxel_count());
        for (std::size_t v = 0; v < frame.size(); ++v) frame[v] = glm::vec3(float(v) * 0.5f, -float(f), 1e-30f * float(v));
        s.frames.push_back(frame);
    }
    io::write_npy(tmp("round.npy"), s);
    Grid placement;
    placement.voxel_size = 0.25;
    placement.origin = {1, 2, 3};
    const Sequence r = io::read_npy(tmp("round.npy"), placement, 30);
    EXPECT_EQ(r.grid.dims, s.grid.dims);
    EXPECT_EQ(r.grid.voxel_size, 0.25);
    EXPECT_EQ(r.grid.origin, glm::dvec3(1, 2, 3));
    ASSERT_EQ(r.frame_count(), 3);
    for (int f = 0; f < 3; ++f) EXPECT_EQ(r.frames[f], s.frames[f]);
    // Data starts on a 64-byte boundary: file size = header + payload.
    std::ifstream in(tmp("round.npy"), std::ios::binary | std::ios::ate);
    EXPECT_EQ(std::size_t(in.tellg()) % 64, (3u * 60u * 12u) % 64);
}

TEST(Npy, ReadsVersion2Headers) {
    write_raw_npy(tmp("v2.npy"), "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 1, 1, 2, 3), }", 2 * 2 * 12, 2);
    EXPECT_EQ(io::read_npy(tmp("v2.npy")).frame_count(), 2);
}

TEST(Npy, RefusesWhatItDoesNotSupport) {
    const std::string p = tmp("bad.npy");
    write_raw_npy(p, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1, 1, 1, 3), }", 24);
    EXPECT_ERROR_WITH(io::read_npy(p), "dtype '<f8' is not supported");
    write_raw_npy(p, "{'descr': '>f4', 'fortran_order': False, 'shape': (1, 1, 1, 1, 3), }", 12);
    EXPECT_ERROR_WITH(io::read_npy(p), "dtype '>f4' is not supported");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': True, 'shape': (1, 1, 1, 1, 3), }", 12);
    EXPECT_ERROR_WITH(io::read_npy(p), "Fortran-order arrays are not supported");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (4, 4, 3), }", 4 * 4 * 12);
    EXPECT_ERROR_WITH(io::read_npy(p), "array shape (4, 4, 3) is not (frames, nz, ny, nx, 3)");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1, 1, 2, 4), }", 32);
    EXPECT_ERROR_WITH(io::read_npy(p), "is not (frames, nz, ny, nx, 3)");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 1, 1, 2, 3), }", 30);
    EXPECT_ERROR_WITH(io::read_npy(p), "holds 30 data bytes, shape needs 48");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (0, 1, 1, 2, 3), }", 0);
    EXPECT_ERROR_WITH(io::read_npy(p), "array shape has an axis of 0");
    {
        std::ofstream out(p, std::ios::binary);
        out << "PK\x03\x04 not an npy";
    }
    EXPECT_ERROR_WITH(io::read_npy(p), "bad magic");
    EXPECT_ERROR_WITH(io::read_npy(tmp("missing.npy")), "missing.npy: cannot open");
}

TEST(Npy, RefusesNaNNamingTheFrame) {
    Sequence s;
    s.grid.dims = {2, 1, 1};
    s.frames = {Frame(2, glm::vec3(0)), Frame(2, glm::vec3(0))};
    s.frames[1][1].x = std::nanf("");
    io::write_npy(tmp("nan.npy"), s);
    EXPECT_ERROR_WITH(io::read_npy(tmp("nan.npy")), "nan.npy: frame 1: voxel (1, 0, 0) has vx = nan");
}

TEST(Npy, RefusesABadFrameRateOrPlacementNamingTheFile) {
    const std::string p = tmp("placement.npy");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1, 1, 2, 3), }", 24);
    EXPECT_ERROR_WITH(io::read_npy(p, {}, 0.0), "placement.npy: frame rate 0.000000 must be finite and > 0");
    EXPECT_ERROR_WITH(io::read_npy(p, {}, -24.0), "placement.npy: frame rate -24");
    EXPECT_ERROR_WITH(io::read_npy(p, {}, std::nan("")), "placement.npy: frame rate nan");
    EXPECT_ERROR_WITH(io::read_npy(p, {}, INFINITY), "placement.npy: frame rate inf");
    Grid zero_voxel;
    zero_voxel.voxel_size = 0.0;
    EXPECT_ERROR_WITH(io::read_npy(p, zero_voxel), "placement.npy: grid: voxel size is 0");
    Grid far;
    far.origin.y = INFINITY;
    EXPECT_ERROR_WITH(io::read_npy(p, far), "placement.npy: grid: origin.y is not finite");
    // The placement's dims are the array's, whatever the caller's say.
    Grid any_dims;
    any_dims.dims = {0, 0, 0};
    any_dims.voxel_size = 0.5;
    const Sequence s = io::read_npy(p, any_dims, 30.0);
    EXPECT_EQ(s.grid.dims, glm::ivec3(2, 1, 1));
    EXPECT_EQ(s.grid.voxel_size, 0.5);
    EXPECT_EQ(s.fps, 30.0);
}

TEST(Npy, FailedWriteLeavesTheOldFile) {
    Sequence s;
    s.grid.dims = {2, 1, 1};
    s.frames = {Frame(2, glm::vec3(1))};
    io::write_npy(tmp("keep.npy"), s);
    Sequence bad = s;
    bad.frames[0].pop_back();
    EXPECT_ERROR_WITH(io::write_npy(tmp("keep.npy"), bad), "frame 0 does not match the grid");
    EXPECT_EQ(io::read_npy(tmp("keep.npy")).frames[0], s.frames[0]);
    EXPECT_ERROR_WITH(io::write_npy("/nonexistent-dir/x.npy", s), "/nonexistent-dir/x.npy: cannot create temporary file");
}

// A header's shape is checked before any size is computed from it: a product past 64 bits is
// refused naming the shape (it used to overflow first: "shape needs -9223372036854775808 bytes").
TEST(Npy, RefusesAShapeTooLargeWithoutOverflowing) {
    const std::string p = tmp("huge.npy");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (100000, 100000, 100000, 100000, 3), }", 24);
    EXPECT_ERROR_WITH(io::read_npy(p), "array shape (100000, 100000, 100000, 100000, 3) is too large");
    try {
        io::read_npy(p);
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()).find("-9223372036854775808"), std::string::npos) << e.what();
    }
    // Every axis at the largest the reader takes (2^24): 2^96 voxels.
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (16777216, 16777216, 16777216, 16777216, 3), }",
                  0);
    EXPECT_ERROR_WITH(io::read_npy(p), "array shape (16777216, 16777216, 16777216, 16777216, 3) is too large");
    // Large but representable: compared with the file's length, never allocated.
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (16777216, 16777216, 1, 1, 3), }", 24);
    EXPECT_ERROR_WITH(io::read_npy(p), "holds 24 data bytes, shape needs 3377699720527872");
}

// A header length is checked against the file's length before the header is read into memory.
TEST(Npy, RefusesAHeaderLongerThanTheFile) {
    const std::string p = tmp("short_header.npy");
    {
        std::ofstream out(p, std::ios::binary);
        out.write("\x93NUMPY\x02\x00", 8);
        const unsigned char len[4] = {0x00, 0x00, 0x08, 0x00};  // 512 KiB of header claimed
        out.write(reinterpret_cast<const char*>(len), 4);
        out << "{'descr': '<f4', ";
    }
    EXPECT_ERROR_WITH(io::read_npy(p), "short_header.npy: npy header is truncated: 524288 bytes claimed, the file has 17 after its prefix");
}

// The header is scanned without std::regex, whose recursion overflowed the stack on a long value.
TEST(Npy, ALongHeaderValueIsRefusedNotRecursedInto) {
    const std::string p = tmp("long_descr.npy");
    write_raw_npy(p, "{'descr': '" + std::string(60000, 'f') + "', 'fortran_order': False, 'shape': (1, 1, 1, 1, 3), }",
                  12);
    EXPECT_ERROR_WITH(io::read_npy(p), "dtype 'ffffffff");
    write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1, 1, 1, 3x), }", 12);
    EXPECT_ERROR_WITH(io::read_npy(p), "npy shape entry ' 3x' is not an integer");
}
