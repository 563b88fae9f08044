// loopfield::io points: "x,y,z ..." text and (N, 3) .npy arrays, in and out.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>

#include "loopfield/io/npy.hpp"
#include "loopfield/io/points.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

// An .npy of `values` written by hand: header dict `dict`, NPY 1.0, the data 64-byte aligned.
template <class T>
void write_raw_npy(const std::string& path, const std::string& dict, const std::vector<T>& values) {
    std::string header = dict;
    header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
    header += '\n';
    std::ofstream out(path, std::ios::binary);
    out.write("\x93NUMPY\x01\x00", 8);
    const unsigned char len[2] = {static_cast<unsigned char>(header.size() & 0xff),
                                  static_cast<unsigned char>(header.size() >> 8)};
    out.write(reinterpret_cast<const char*>(len), 2);
    out << header;
    out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(T)));
}

TEST(Points, TextGivesThePointsInOrder) {
    const std::vector<glm::dvec3> p = io::parse_points(" 1,2,3\t-0.5,0,1e3 ");
    ASSERT_EQ(p.size(), 2u);
    EXPECT_EQ(p[0], glm::dvec3(1, 2, 3));
    EXPECT_EQ(p[1], glm::dvec3(-0.5, 0, 1000));
    test::expect_error([] { io::parse_points("1,2,3 4,5"); }, {"point '4,5' is not x,y,z"});
    test::expect_error([] { io::parse_points("1,2,3,4"); }, {"point '1,2,3,4' is not x,y,z"});
    test::expect_error([] { io::parse_points("1,inf,3"); }, {"point '1,inf,3' is not x,y,z"});
    test::expect_error([] { io::parse_points("  "); }, {"no points"});
}

TEST(Points, Float32AndFloat64ArraysReadBack) {
    const std::string dir = test::scratch_dir("points");
    write_raw_npy<float>(dir + "/f4.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                         {1.5f, 2, 3, 4, 5, -6.25f});
    write_raw_npy<double>(dir + "/f8.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 3), }",
                          {0.1, 0.2, 0.3});
    const std::vector<glm::dvec3> f4 = io::read_points_npy(dir + "/f4.npy");
    ASSERT_EQ(f4.size(), 2u);
    EXPECT_EQ(f4[0], glm::dvec3(1.5, 2, 3));
    EXPECT_EQ(f4[1], glm::dvec3(4, 5, -6.25));
    EXPECT_EQ(io::read_points_npy(dir + "/f8.npy"), std::vector<glm::dvec3>{glm::dvec3(0.1, 0.2, 0.3)});
}

TEST(Points, RefusalsNameTheFileAndWhatItHolds) {
    const std::string dir = test::scratch_dir("points_refused");
    write_raw_npy<float>(dir + "/shape.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (4, 2), }",
                         std::vector<float>(8, 0.0f));
    write_raw_npy<std::int32_t>(dir + "/int.npy", "{'descr': '<i4', 'fortran_order': False, 'shape': (1, 3), }",
                                {1, 2, 3});
    write_raw_npy<float>(dir + "/short.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                         {1, 2, 3});
    write_raw_npy<float>(dir + "/nan.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }",
                         {1, 2, 3, 4, std::nanf(""), 6});
    write_raw_npy<float>(dir + "/fortran.npy", "{'descr': '<f4', 'fortran_order': True, 'shape': (1, 3), }",
                         {1, 2, 3});
    test::expect_error([&] { io::read_points_npy(dir + "/shape.npy"); },
                       {"shape.npy: array shape (4, 2) is not (N, 3) with N >= 1"});
    test::expect_error([&] { io::read_points_npy(dir + "/int.npy"); },
                       {"int.npy: dtype '<i4' is not supported; points are float32 ('<f4') or float64 ('<f8')"});
    test::expect_error([&] { io::read_points_npy(dir + "/short.npy"); }, {"short.npy: holds 12 data bytes", "needs 24"});
    test::expect_error([&] { io::read_points_npy(dir + "/nan.npy"); }, {"nan.npy: point 1 (row 1) is not finite"});
    test::expect_error([&] { io::read_points_npy(dir + "/fortran.npy"); }, {"Fortran-order arrays are not supported"});
    test::expect_error([&] { io::read_points_npy(dir + "/absent.npy"); }, {"absent.npy: cannot open for reading"});
    // A file of frames is no points file, and the reverse.
    Sequence frames;
    frames.grid.dims = {1, 1, 1};
    frames.frames = {Frame(1)};
    io::write_npy(dir + "/frames.npy", frames);
    test::expect_error([&] { io::read_points_npy(dir + "/frames.npy"); }, {"array shape (1, 1, 1, 1, 3) is not (N, 3)"});
    test::expect_error([&] { io::read_npy(dir + "/shape.npy"); }, {"array shape (4, 2) is not (frames, nz, ny, nx, 3)"});
}

TEST(Points, VectorsWrittenReadBackAsPoints) {
    const std::string dir = test::scratch_dir("vectors");
    const std::vector<glm::vec3> v = {{1, 2, 3}, {-4.5f, 0, 1e-3f}, {7, 8, 9}};
    io::write_vectors_npy(dir + "/v.npy", v);
    const std::vector<glm::dvec3> back = io::read_points_npy(dir + "/v.npy");
    ASSERT_EQ(back.size(), v.size());
    for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(glm::vec3(back[i]), v[i]) << i;
    std::ifstream in(dir + "/v.npy", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(bytes.size() % 4, 0u);
    EXPECT_EQ((bytes.size() - v.size() * 12) % 64, 0u);  // the data starts on a 64-byte boundary
    EXPECT_NE(bytes.find("'shape': (3, 3), }"), std::string::npos);
    EXPECT_EQ(test::temp_files_in(dir), 0);
}

}  // namespace
}  // namespace loopfield
