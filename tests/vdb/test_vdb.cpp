// loopfield::vdb — reading velocity caches (a real Blender fire cache, synthetic files) and writing frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include <glm/geometric.hpp>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include "loopfield/error.hpp"
#include "loopfield/io/vdb.hpp"

namespace fs = std::filesystem;
using namespace loopfield;
using io::VdbDomainRule;
using io::VdbReadOptions;

namespace {

const std::string kFireDir = std::string(LOOPFIELD_SHARED_DATA) + "/vdb/blender-fire";
const std::string kFirePattern = kFireDir + "/fluid_data_%04d.vdb";

std::string fire_file(int frame) {
    char name[64];
    std::snprintf(name, sizeof name, "/fluid_data_%04d.vdb", frame);
    return kFireDir + name;
}

// The fire's velocity as stored (Mantaflow's units), to compare with the raw file's values.
VdbReadOptions as_stored() {
    VdbReadOptions o;
    o.velocity_unit = io::VdbVelocityUnit::world_per_second;
    return o;
}

// A fresh scratch directory per test.
std::string scratch(const std::string& name) {
    const fs::path dir = fs::path(LOOPFIELD_TEST_TMP) / ("vdb_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

openvdb::GridBase::Ptr read_raw(const std::string& path, const std::string& grid) {
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open(false);
    return file.readGrid(grid);
}

void write_raw(const std::string& path, const openvdb::GridPtrVec& grids,
               uint32_t compression = openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK) {
    openvdb::initialize();
    openvdb::io::File file(path);
    file.setCompression(compression);
    file.write(grids);
    file.close();
}

// The value OpenVDB's staggered convention gives at a voxel centre, from the raw faces:
// voxel c stores x on its face at x - 1/2, so the centre averages c and c + x (and y, z alike).
glm::vec3 centre_from_faces(const openvdb::Vec3SGrid& grid, const openvdb::Coord& c) {
    auto acc = grid.getConstAccessor();
    auto face = [&](const openvdb::Coord& at) {
        openvdb::Vec3s v;
        return acc.probeValue(at, v) ? v : grid.background();  // inactive voxels take the background
    };
    const openvdb::Vec3s f = face(c);
    return 0.5f * glm::vec3(f.x() + face(c.offsetBy(1, 0, 0)).x(), f.y() + face(c.offsetBy(0, 1, 0)).y(),
                            f.z() + face(c.offsetBy(0, 0, 1)).z());
}

template <typename F>
void expect_error_containing(F&& call, const std::string& text) {
    try {
        call();
        ADD_FAILURE() << "expected loopfield::Error containing '" << text << "'";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
}

// The Blender cache, read once with gaps filled (reading takes a moment).
class BlenderFire : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        if (!fs::exists(fire_file(88))) return;
        VdbReadOptions o = as_stored();
        o.fill_gaps = true;
        fire_ = new io::VdbSequence(io::read_vdb_sequence(kFirePattern, o));
    }
    static void TearDownTestSuite() {
        delete fire_;
        fire_ = nullptr;
    }
    void SetUp() override {
        if (!fire_) GTEST_SKIP() << "Blender fire cache not found in " << kFireDir;
    }
    static const io::VdbSequence& fire() { return *fire_; }
    // Index of frame number n in the filled sequence.
    static int at(int frame_number) { return frame_number - 88; }

private:
    static io::VdbSequence* fire_;
};
io::VdbSequence* BlenderFire::fire_ = nullptr;

}  // namespace

// ---- the real Blender (Mantaflow) fire cache ----

TEST_F(BlenderFire, VelocityGridIsStaggeredHalfFloat) {
    const auto& r = fire().report;
    EXPECT_EQ(r.grid_name, "velocity");  // Blender's name; found by the default rule (vel, velocity, v)
    EXPECT_EQ(r.grid_class, "staggered");
    EXPECT_TRUE(r.staggered);
    EXPECT_TRUE(r.half_float);
    const auto grids = io::list_vdb_grids(fire_file(88));
    bool listed = false;
    for (const auto& g : grids)
        if (g.name == "velocity") listed = g.value_type == "vec3s" && g.grid_class == "staggered";
    EXPECT_TRUE(listed);
}

TEST_F(BlenderFire, DomainIsTheFileBaseResolution) {
    const auto& r = fire().report;
    EXPECT_EQ(r.domain_rule, VdbDomainRule::base_resolution);
    EXPECT_EQ(r.domain.min, glm::ivec3(0, 0, 0));
    EXPECT_EQ(r.domain.max, glm::ivec3(45, 16, 81));
    EXPECT_EQ(fire().sequence.grid.dims, glm::ivec3(46, 17, 82));  // file_base_resolution in the files
    EXPECT_NE(r.describe().find("file_base_resolution"), std::string::npos) << r.describe();
}

TEST_F(BlenderFire, VoxelSizeAndOriginFollowTheTransform) {
    const auto raw = read_raw(fire_file(88), "velocity");
    const double h = raw->transform().voxelSize()[0];
    EXPECT_NEAR(h, 0.272157, 1e-6);
    const Grid& g = fire().sequence.grid;
    EXPECT_DOUBLE_EQ(g.voxel_size, h);
    // Voxel (i, j, k)'s centre is OpenVDB's index-to-world of (i, j, k): the same point both ways.
    for (const glm::ivec3 c : {glm::ivec3(0, 0, 0), glm::ivec3(45, 16, 81), glm::ivec3(20, 8, 40)}) {
        const openvdb::Vec3d w = raw->transform().indexToWorld(openvdb::Coord(c.x, c.y, c.z));
        const glm::dvec3 ours = g.voxel_center(c.x, c.y, c.z);
        EXPECT_NEAR(ours.x, w.x(), 1e-9);
        EXPECT_NEAR(ours.y, w.y(), 1e-9);
        EXPECT_NEAR(ours.z, w.z(), 1e-9);
    }
}

TEST_F(BlenderFire, GapWithoutFillGapsNamesTheMissingFrame) {
    expect_error_containing([] { io::read_vdb_sequence(kFirePattern); }, "frame 91 is missing");
    expect_error_containing([] { io::read_vdb_sequence(kFireDir); }, "frame 91 is missing");
}

TEST_F(BlenderFire, FillGapsMakesFrame91TheMeanOf90And92) {
    const auto& s = fire().sequence;
    const auto& r = fire().report;
    ASSERT_EQ(s.frame_count(), 15);  // 88..102
    EXPECT_EQ(r.files.size(), 14u);
    EXPECT_EQ(r.filled_frames, std::vector<long long>{91});
    EXPECT_EQ(r.frame_numbers.front(), 88);
    EXPECT_EQ(r.frame_numbers.back(), 102);
    const Frame& f90 = s.frames[at(90)];
    const Frame& f91 = s.frames[at(91)];
    const Frame& f92 = s.frames[at(92)];
    double moving = 0.0;
    for (std::size_t i = 0; i < f91.size(); ++i) {
        const glm::vec3 mean = 0.5f * (f90[i] + f92[i]);
        ASSERT_FLOAT_EQ(f91[i].x, mean.x) << "voxel " << i;
        ASSERT_FLOAT_EQ(f91[i].y, mean.y) << "voxel " << i;
        ASSERT_FLOAT_EQ(f91[i].z, mean.z) << "voxel " << i;
        moving += std::abs(f92[i].z - f90[i].z);
    }
    EXPECT_GT(moving, 0.0);  // the neighbours differ: the mean is a real interpolation
    EXPECT_NE(r.describe().find("filled missing frame 91"), std::string::npos) << r.describe();
}

TEST_F(BlenderFire, StaggeredFacesAveragedToCentresMatchTheRawFile) {
    const auto raw = openvdb::gridPtrCast<openvdb::Vec3SGrid>(read_raw(fire_file(90), "velocity"));
    ASSERT_TRUE(raw);
    const Frame& frame = fire().sequence.frames[at(90)];
    const Grid& g = fire().sequence.grid;
    // The fastest voxels (where an off-by-one face would show most), a voxel at the domain's upper
    // corner and one just below the active box (fed only by its upper faces).
    openvdb::Coord fastest(0, 0, 0);
    float best = -1.0f;
    for (auto it = raw->cbeginValueOn(); it; ++it)
        if (it->length() > best) best = it->length(), fastest = it.getCoord();
    ASSERT_GT(best, 0.5f);
    const openvdb::CoordBBox active = raw->evalActiveVoxelBoundingBox();
    const openvdb::Coord probes[] = {fastest, fastest.offsetBy(1, 0, 0), fastest.offsetBy(0, -1, 2),
                                     openvdb::Coord(45, 16, 81), active.min().offsetBy(-1, 0, 0),
                                     openvdb::Coord(22, 8, 30)};
    auto acc = raw->getConstAccessor();
    for (const openvdb::Coord& c : probes) {
        ASSERT_TRUE(c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < g.dims.x && c.y() < g.dims.y && c.z() < g.dims.z) << c;
        const glm::vec3 expected = centre_from_faces(*raw, c);
        const glm::vec3 got = frame[g.index(c.x(), c.y(), c.z())];
        EXPECT_FLOAT_EQ(got.x, expected.x) << c;
        EXPECT_FLOAT_EQ(got.y, expected.y) << c;
        EXPECT_FLOAT_EQ(got.z, expected.z) << c;
        // OpenVDB's own staggered sampler agrees at the voxel centre.
        const openvdb::Vec3s sampled = openvdb::tools::StaggeredBoxSampler::sample(raw->tree(), openvdb::Vec3R(c.asVec3d()));
        EXPECT_NEAR(got.x, sampled.x(), 1e-5) << c;
        EXPECT_NEAR(got.y, sampled.y(), 1e-5) << c;
        EXPECT_NEAR(got.z, sampled.z(), 1e-5) << c;
    }
    // By hand at the fastest voxel: the raw x faces at i and i + 1, averaged.
    const float fx0 = acc.getValue(fastest).x(), fx1 = acc.getValue(fastest.offsetBy(1, 0, 0)).x();
    EXPECT_FLOAT_EQ(frame[g.index(fastest.x(), fastest.y(), fastest.z())].x, 0.5f * (fx0 + fx1));
}

TEST_F(BlenderFire, FrameSourceLoadsTheSameFramesOnDemand) {
    VdbReadOptions o = as_stored();
    o.fill_gaps = true;
    io::VdbFrameSource source(kFireDir, o);
    EXPECT_EQ(source.frame_count(), 15);
    EXPECT_EQ(source.grid(), fire().sequence.grid);
    EXPECT_EQ(source.fps(), fire().sequence.fps);
    EXPECT_EQ(source.report().filled_frames, std::vector<long long>{91});
    // Out of order, the filled frame first: each frame is the one read_vdb_sequence made.
    for (const int n : {91, 102, 88, 90, 92}) EXPECT_EQ(*source.load(at(n)), fire().sequence.frames[at(n)]) << n;
    expect_error_containing([&] { source.load(15); }, "frame 15 requested");
    expect_error_containing([&] { source.load(-1); }, "frame -1 requested");
}

TEST_F(BlenderFire, ActiveDomainIsTheUnionOfActiveBoxesPlusTheLowerFaces) {
    VdbReadOptions o = as_stored();
    o.grid = "velocity";
    o.domain = VdbDomainRule::active_union;
    const std::string two = scratch("fire_two");
    fs::copy_file(fire_file(88), two + "/fluid_data_0088.vdb");
    fs::copy_file(fire_file(89), two + "/fluid_data_0089.vdb");
    const auto read = io::read_vdb_sequence(two, o);
    openvdb::CoordBBox expected = read_raw(fire_file(88), "velocity")->evalActiveVoxelBoundingBox();
    expected.expand(read_raw(fire_file(89), "velocity")->evalActiveVoxelBoundingBox());
    EXPECT_EQ(read.report.domain_rule, VdbDomainRule::active_union);
    EXPECT_EQ(read.report.domain.min, glm::ivec3(expected.min().x() - 1, expected.min().y() - 1, expected.min().z() - 1));
    EXPECT_EQ(read.report.domain.max, glm::ivec3(expected.max().x(), expected.max().y(), expected.max().z()));
    // Same voxels as in the base-resolution read, shifted by the domain's corner.
    const Grid& g = read.sequence.grid;
    const Grid& full = fire().sequence.grid;
    const glm::ivec3 c = glm::ivec3(22, 8, 30) - read.report.domain.min;
    const glm::vec3 a = read.sequence.frames[1][g.index(c.x, c.y, c.z)];
    const glm::vec3 b = fire().sequence.frames[at(89)][full.index(22, 8, 30)];
    EXPECT_EQ(a, b);
    EXPECT_NEAR(g.voxel_center(c.x, c.y, c.z).x, full.voxel_center(22, 8, 30).x, 1e-9);
}

TEST_F(BlenderFire, UserBoxDomain) {
    VdbReadOptions o = as_stored();
    o.domain = VdbDomainRule::user_box;
    o.box = {glm::ivec3(10, 2, 20), glm::ivec3(19, 11, 39)};
    const auto read = io::read_vdb_sequence(fire_file(88), o);
    EXPECT_EQ(read.sequence.grid.dims, glm::ivec3(10, 10, 20));
    EXPECT_EQ(read.report.domain_rule, VdbDomainRule::user_box);
    const Grid& g = read.sequence.grid;
    EXPECT_EQ(read.sequence.frames[0][g.index(3, 4, 5)], fire().sequence.frames[0][fire().sequence.grid.index(13, 6, 25)]);
}

TEST_F(BlenderFire, PatternsAndDirectoryFindTheSameFiles) {
    VdbReadOptions o;
    o.fill_gaps = true;
    o.domain = VdbDomainRule::user_box;  // a small box keeps this quick
    o.box = {glm::ivec3(20, 5, 20), glm::ivec3(23, 8, 23)};
    const auto by_hash = io::read_vdb_sequence(kFireDir + "/fluid_data_####.vdb", o);
    const auto by_dir = io::read_vdb_sequence(kFireDir, o);
    EXPECT_EQ(by_hash.report.files, fire().report.files);
    EXPECT_EQ(by_dir.report.files, fire().report.files);
}

TEST_F(BlenderFire, MissingGridListsTheFilesGrids) {
    VdbReadOptions o;
    o.grid = "vel";
    expect_error_containing([&] { io::read_vdb_sequence(fire_file(88), o); }, "density (float, fog volume)");
    expect_error_containing([&] { io::read_vdb_sequence(fire_file(88), o); }, "velocity (vec3s, staggered)");
    o.grid = "density";
    expect_error_containing([&] { io::read_vdb_sequence(fire_file(88), o); }, "not 3-vectors");
    o.grid = "velocity";
    o.domain = VdbDomainRule::user_box;
    o.box = {glm::ivec3(5, 5, 5), glm::ivec3(4, 9, 9)};
    expect_error_containing([&] { io::read_vdb_sequence(fire_file(88), o); }, "empty");
}

// ---- synthetic files with known answers ----

TEST(VdbRead, KnownStaggeredFieldComesOutAtVoxelCentres) {
    // Faces of the field v(X) = (X^2, 3 - Y, 0.5 Z) in index space: voxel (i, j, k) stores x at
    // X = i - 1/2, y at Y = j - 1/2, z at Z = k - 1/2. The centre values are the face averages:
    // (i^2 + 1/4, 3 - j, 0.5 k); a face read one voxel off would give different numbers.
    const int n = 6;
    const double h = 0.25;
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("vel");
    grid->setGridClass(openvdb::GRID_STAGGERED);
    auto xf = openvdb::math::Transform::createLinearTransform(h);
    xf->postTranslate(openvdb::Vec3d(1.0, -2.0, 3.0));
    grid->setTransform(xf);
    auto acc = grid->getAccessor();
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) {
                const float X = i - 0.5f, Y = j - 0.5f, Z = k - 0.5f;
                acc.setValue(openvdb::Coord(i, j, k), openvdb::Vec3s(X * X, 3.0f - Y, 0.5f * Z));
            }
    const std::string dir = scratch("staggered");
    write_raw(dir + "/mac_0001.vdb", {grid});

    VdbReadOptions o;
    o.domain = VdbDomainRule::user_box;
    o.box = {glm::ivec3(0), glm::ivec3(n - 1)};
    const auto read = io::read_vdb_sequence(dir + "/mac_%04d.vdb", o);
    const Grid& g = read.sequence.grid;
    ASSERT_EQ(g.dims, glm::ivec3(n));
    EXPECT_DOUBLE_EQ(g.voxel_size, h);
    // Voxel (0, 0, 0)'s centre is the translation; the domain's corner half a voxel below.
    EXPECT_NEAR(g.origin.x, 1.0 - 0.5 * h, 1e-12);
    EXPECT_NEAR(g.origin.y, -2.0 - 0.5 * h, 1e-12);
    EXPECT_NEAR(g.origin.z, 3.0 - 0.5 * h, 1e-12);
    EXPECT_TRUE(read.report.staggered);
    const Frame& f = read.sequence.frames[0];
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const glm::vec3 v = f[g.index(i, j, k)];
                ASSERT_FLOAT_EQ(v.x, float(i * i) + 0.25f) << i << " " << j << " " << k;
                ASSERT_FLOAT_EQ(v.y, 3.0f - float(j)) << i << " " << j << " " << k;
                ASSERT_FLOAT_EQ(v.z, 0.5f * float(k)) << i << " " << j << " " << k;
            }
}

TEST(VdbRead, CellCentredGridIsCopiedAndInactiveVoxelsTakeTheBackground) {
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.5f, 0.0f, -1.0f));
    grid->setName("v");
    grid->tree().setValueOn(openvdb::Coord(2, 3, 4), openvdb::Vec3s(1.0f, 2.0f, 3.0f));
    grid->tree().setValueOn(openvdb::Coord(5, 3, 4), openvdb::Vec3s(4.0f, 5.0f, 6.0f));
    grid->tree().setValueOff(openvdb::Coord(3, 3, 4), openvdb::Vec3s(9.0f, 9.0f, 9.0f));  // inactive, not background
    const std::string dir = scratch("centred");
    write_raw(dir + "/one.vdb", {grid});
    const auto read = io::read_vdb_sequence(dir + "/one.vdb");
    EXPECT_EQ(read.report.domain_rule, VdbDomainRule::active_union);
    EXPECT_EQ(read.report.domain.min, glm::ivec3(2, 3, 4));
    EXPECT_EQ(read.report.domain.max, glm::ivec3(5, 3, 4));
    EXPECT_FALSE(read.report.staggered);
    const Frame& f = read.sequence.frames[0];
    ASSERT_EQ(f.size(), 4u);
    EXPECT_EQ(f[0], glm::vec3(1, 2, 3));
    EXPECT_EQ(f[1], glm::vec3(0.5f, 0.0f, -1.0f));
    EXPECT_EQ(f[2], glm::vec3(0.5f, 0.0f, -1.0f));
    EXPECT_EQ(f[3], glm::vec3(4, 5, 6));
    EXPECT_NE(read.report.fps_source.find("default"), std::string::npos);
}

TEST(VdbRead, ZipCompressedFileReadsLikeBlosc) {
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("vel");
    for (int i = 0; i < 20; ++i) grid->tree().setValueOn(openvdb::Coord(i, i % 3, 2 * i), openvdb::Vec3s(float(i), 1.0f, -2.0f));
    const std::string dir = scratch("zip");
    write_raw(dir + "/zip.vdb", {grid}, openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
    write_raw(dir + "/blosc.vdb", {grid});
    const auto zip = io::read_vdb_sequence(dir + "/zip.vdb");
    const auto blosc = io::read_vdb_sequence(dir + "/blosc.vdb");
    EXPECT_EQ(zip.sequence.grid, blosc.sequence.grid);
    EXPECT_EQ(zip.sequence.frames, blosc.sequence.frames);
    EXPECT_EQ(zip.sequence.frames[0][zip.sequence.grid.index(7, 1, 14)], glm::vec3(7.0f, 1.0f, -2.0f));
}

TEST(VdbRead, BaseResolutionGrowsToHoldActiveVoxelsOutsideIt) {
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("vel");
    grid->insertMeta("file_base_resolution", openvdb::Vec3IMetadata(openvdb::Vec3i(4, 4, 4)));
    grid->tree().setValueOn(openvdb::Coord(1, 1, 1), openvdb::Vec3s(1.0f));
    grid->tree().setValueOn(openvdb::Coord(5, 1, 2), openvdb::Vec3s(2.0f));  // outside [0, 3]
    const std::string dir = scratch("grown");
    write_raw(dir + "/g.vdb", {grid});
    const auto read = io::read_vdb_sequence(dir + "/g.vdb");
    EXPECT_EQ(read.report.domain_rule, VdbDomainRule::base_resolution);
    EXPECT_EQ(read.report.domain.min, glm::ivec3(0));
    EXPECT_EQ(read.report.domain.max, glm::ivec3(5, 3, 3));
    EXPECT_NE(read.report.domain_reason.find("grown"), std::string::npos) << read.report.domain_reason;
    EXPECT_EQ(read.sequence.frames[0][read.sequence.grid.index(5, 1, 2)], glm::vec3(2.0f));
    VdbReadOptions strict;
    strict.domain = VdbDomainRule::base_resolution;
    const auto cut = io::read_vdb_sequence(dir + "/g.vdb", strict);  // asked for: the writer's box, and said so
    EXPECT_EQ(cut.report.domain.max, glm::ivec3(3, 3, 3));
    EXPECT_NE(cut.report.domain_reason.find("dropped"), std::string::npos) << cut.report.domain_reason;
}

TEST(VdbRead, StaggeredWallFacesDoNotWidenTheWritersDomain) {
    // Blender-like: active faces on the domain's lowest wall (index 0) stay inside file_base_resolution.
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("velocity");
    grid->setGridClass(openvdb::GRID_STAGGERED);
    grid->insertMeta("file_base_resolution", openvdb::Vec3IMetadata(openvdb::Vec3i(3, 3, 3)));
    grid->tree().setValueOn(openvdb::Coord(0, 0, 0), openvdb::Vec3s(2.0f, 4.0f, 6.0f));
    const std::string dir = scratch("wall");
    write_raw(dir + "/w.vdb", {grid});
    const auto read = io::read_vdb_sequence(dir + "/w.vdb");
    EXPECT_EQ(read.report.domain.min, glm::ivec3(0));
    EXPECT_EQ(read.report.domain.max, glm::ivec3(2));
    EXPECT_EQ(read.sequence.frames[0][0], glm::vec3(1.0f, 2.0f, 3.0f));  // half of each face, the other is 0
    VdbReadOptions active;
    active.domain = VdbDomainRule::active_union;  // the active rule does widen: voxel -1 sees face 0
    EXPECT_EQ(io::read_vdb_sequence(dir + "/w.vdb", active).report.domain.min, glm::ivec3(-1));
}

TEST(VdbRead, RefusesRotatedAndNonUniformTransforms) {
    const std::string dir = scratch("transforms");
    auto make = [](const openvdb::math::Transform::Ptr& xf) {
        auto g = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        g->setName("vel");
        g->tree().setValueOn(openvdb::Coord(0, 0, 0), openvdb::Vec3s(1.0f));
        g->setTransform(xf);
        return g;
    };
    auto rotated = openvdb::math::Transform::createLinearTransform(0.1);
    rotated->postRotate(0.3, openvdb::math::Z_AXIS);
    write_raw(dir + "/rotated.vdb", {make(rotated)});
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/rotated.vdb"); }, "rotated");

    openvdb::Mat4d scale = openvdb::Mat4d::identity();
    scale.setToScale(openvdb::Vec3d(0.1, 0.2, 0.1));
    write_raw(dir + "/stretched.vdb", {make(openvdb::math::Transform::createLinearTransform(scale))});
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/stretched.vdb"); }, "uniform");
}

TEST(VdbRead, NoVelocityGridListsWhatTheFileHas) {
    auto density = openvdb::FloatGrid::create(0.0f);
    density->setName("density");
    density->setGridClass(openvdb::GRID_FOG_VOLUME);
    const std::string dir = scratch("novel");
    write_raw(dir + "/smoke.vdb", {density});
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/smoke.vdb"); },
                            "no velocity grid (looked for vel, velocity, v); the file has density (float, fog volume)");
    openvdb::GridPtrVec split;
    for (const char* name : {"vel.x", "vel.y", "vel.z"}) {
        auto g = openvdb::FloatGrid::create(0.0f);
        g->setName(name);
        split.push_back(g);
    }
    write_raw(dir + "/split.vdb", split);
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/split.vdb"); }, "merge them into one vector grid");
}

TEST(VdbRead, InvalidInputsFailCleanly) {
    const std::string dir = scratch("invalid");
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/nothing_%04d.vdb"); }, "no file matches");
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/absent.vdb"); }, "absent.vdb: file or directory does not exist");
    expect_error_containing([&] { io::read_vdb_sequence(dir); }, "no .vdb file");
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/a_%4d.vdb"); }, "%d or %0Nd");
    expect_error_containing([&] { io::read_vdb_sequence(""); }, "empty");
    VdbReadOptions o;
    o.fps = -1.0;
    expect_error_containing([&] { io::read_vdb_sequence(dir, o); }, "frame rate");
    {
        std::ofstream junk(dir + "/junk.vdb");
        junk << "not a vdb file";
    }
    expect_error_containing([&] { io::read_vdb_sequence(dir + "/junk.vdb"); }, "junk.vdb: OpenVDB could not read");
}

TEST(VdbRead, DirectoryWithTwoSequencesAsksForAPattern) {
    const std::string dir = scratch("two_sequences");
    auto g = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    g->setName("vel");
    write_raw(dir + "/fire_0001.vdb", {g});
    write_raw(dir + "/smoke_0001.vdb", {g});
    expect_error_containing([&] { io::read_vdb_sequence(dir); }, "more than one sequence");
    expect_error_containing([&] { io::read_vdb_sequence(dir); }, "fire_%04d.vdb (1 file)");
    expect_error_containing([&] { io::read_vdb_sequence(dir); }, "smoke_%04d.vdb (1 file)");
    expect_error_containing([&] { io::read_vdb_sequence(dir); }, "give a pattern such as " + dir + "/");
}

// ---- writing ----

namespace {

Grid test_grid() {
    Grid g;
    g.dims = {7, 5, 9};
    g.origin = {-1.0, 0.5, 2.0};
    g.voxel_size = 0.2;
    return g;
}

// A swirl that is zero on part of the grid and small elsewhere, so the tolerance matters.
Frame test_frame(const Grid& g, float phase) {
    Frame f(g.voxel_count());
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x) {
                const float s = 0.02f * float(z * z);  // 0 at z = 0, below the tolerance at z = 1
                f[g.index(x, y, z)] = s * glm::vec3(std::sin(x + phase), std::cos(y - phase), 0.3f * float(x - y));
            }
    return f;
}

}  // namespace

TEST(VdbWrite, RoundTripEqualWithinTheTolerance) {
    const Grid g = test_grid();
    const std::string dir = scratch("roundtrip");
    io::VdbWriteOptions w;
    w.tolerance = 0.05f;
    w.fps = 30.0;
    w.loop_length = 3;
    for (int t = 0; t < 3; ++t) {
        w.frame_index = t;
        char name[32];
        std::snprintf(name, sizeof name, "/loop_%04d.vdb", t);
        io::write_vdb_frame(dir + name, g, test_frame(g, float(t)), w);
    }
    const auto read = io::read_vdb_sequence(dir + "/loop_%04d.vdb");
    EXPECT_EQ(read.sequence.grid.dims, g.dims);  // full domain restored from file_base_resolution
    EXPECT_NEAR(read.sequence.grid.origin.x, g.origin.x, 1e-12);
    EXPECT_NEAR(read.sequence.grid.origin.y, g.origin.y, 1e-12);
    EXPECT_NEAR(read.sequence.grid.origin.z, g.origin.z, 1e-12);
    EXPECT_DOUBLE_EQ(read.sequence.grid.voxel_size, g.voxel_size);
    EXPECT_DOUBLE_EQ(read.sequence.fps, 30.0);  // frame_rate metadata
    ASSERT_EQ(read.sequence.frame_count(), 3);
    std::size_t dropped = 0, dropped_nonzero = 0;
    for (int t = 0; t < 3; ++t) {
        const Frame in = test_frame(g, float(t));
        const Frame& out = read.sequence.frames[t];
        for (std::size_t i = 0; i < in.size(); ++i) {
            const float m = glm::length(in[i]);
            if (m > w.tolerance) {
                ASSERT_EQ(out[i], in[i]) << "voxel " << i;  // float32 stored exactly
            } else {
                ASSERT_EQ(out[i], glm::vec3(0.0f)) << "voxel " << i;
                ASSERT_LE(glm::length(out[i] - in[i]), w.tolerance);
                ++dropped;
                dropped_nonzero += m > 0.0f;
            }
        }
    }
    EXPECT_GE(dropped, std::size_t(g.dims.x * g.dims.y * 3));  // the z = 0 slices at least: sparse output
    EXPECT_GT(dropped_nonzero, 0u);                             // and small non-zero voxels: the tolerance acts

    const auto raw = read_raw(dir + "/loop_0002.vdb", "vel");
    EXPECT_EQ(raw->getGridClass(), openvdb::GRID_UNKNOWN);
    EXPECT_EQ(raw->getVectorType(), openvdb::VEC_CONTRAVARIANT_RELATIVE);
    EXPECT_EQ(raw->metaValue<int32_t>("loop_length"), 3);
    EXPECT_EQ(raw->metaValue<int32_t>("frame_index"), 2);
    EXPECT_DOUBLE_EQ(raw->metaValue<double>("frame_rate"), 30.0);
    // OpenVDB's own world placement of voxel (3, 2, 4) is our voxel centre.
    const openvdb::Vec3d w342 = raw->transform().indexToWorld(openvdb::Coord(3, 2, 4));
    EXPECT_NEAR(w342.x(), g.voxel_center(3, 2, 4).x, 1e-12);
    EXPECT_NEAR(w342.z(), g.voxel_center(3, 2, 4).z, 1e-12);
    for (const auto& entry : fs::directory_iterator(dir))
        EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << "temporary file left: " << entry.path();
}

TEST(VdbWrite, RoundTripKeepsTheVoxelSizeAndAnExactOriginExactly) {
    const std::string dir = scratch("exact_placement");
    // The transform stores the first voxel's centre, origin + h / 2: an origin of 0 comes back exactly
    // whatever h, others when that sum is exact too (dyadic h). 0.02 gave an origin of 1.7e-18 and a
    // voxel size an ulp off, OpenVDB's transform copy turning h into sqrt(h * h).
    struct Placement {
        double h;
        glm::dvec3 origin;
    };
    for (const Placement& p : {Placement{0.02, glm::dvec3(0.0)}, Placement{0.1, glm::dvec3(0.0)},
                               Placement{0.3, glm::dvec3(0.0)}, Placement{0.7, glm::dvec3(0.0)},
                               Placement{1.0 / 3.0, glm::dvec3(0.0)}, Placement{0.125, glm::dvec3(-2.0, 4.0, 8.5)},
                               Placement{0.25, glm::dvec3(-0.75, 1e3, 3.0)}}) {
        Grid g;
        g.dims = {3, 2, 4};
        g.origin = p.origin;
        g.voxel_size = p.h;
        const std::string path = dir + "/exact.vdb";
        io::write_vdb_frame(path, g, Frame(g.voxel_count(), glm::vec3(1.0f, 2.0f, 3.0f)));
        const Grid read = io::VdbFrameSource(path).grid();
        EXPECT_EQ(read.voxel_size, p.h) << "h " << p.h;
        for (int a = 0; a < 3; ++a) EXPECT_EQ(read.origin[a], p.origin[a]) << "h " << p.h << ", axis " << a;
        EXPECT_TRUE(io::read_vdb_sequence(path).sequence.grid.origin == p.origin) << "h " << p.h;
    }
}

TEST(VdbRead, ListGridsGivesEachGridsActiveVoxels) {
    const std::string dir = scratch("list_grids");
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1.0f, 0.0f, 0.0f));
    vel->tree().setValue(openvdb::Coord(4, 2, 9), openvdb::Vec3s(0.0f, 1.0f, 0.0f));
    auto density = openvdb::FloatGrid::create();
    density->setName("density");
    density->setGridClass(openvdb::GRID_FOG_VOLUME);
    density->tree().setValue(openvdb::Coord(-1, 0, 0), 0.5f);
    auto empty = openvdb::FloatGrid::create();
    empty->setName("temperature");
    write_raw(dir + "/three.vdb", {density, vel, empty});

    std::map<std::string, io::VdbGridInfo> grids;  // OpenVDB's file order is its own
    for (const io::VdbGridInfo& g : io::list_vdb_grids(dir + "/three.vdb")) grids[g.name] = g;
    ASSERT_EQ(grids.size(), 3u);
    EXPECT_EQ(grids["density"].value_type, "float");
    EXPECT_EQ(grids["density"].grid_class, "fog volume");
    EXPECT_EQ(grids["density"].active_voxels, 1);
    EXPECT_EQ(grids["density"].active.min, glm::ivec3(-1, 0, 0));
    EXPECT_EQ(grids["density"].active.max, glm::ivec3(-1, 0, 0));
    EXPECT_EQ(grids["vel"].value_type, "vec3s");
    EXPECT_EQ(grids["vel"].active_voxels, 2);
    EXPECT_EQ(grids["vel"].active.min, glm::ivec3(1, 2, 3));
    EXPECT_EQ(grids["vel"].active.max, glm::ivec3(4, 2, 9));
    EXPECT_EQ(grids["temperature"].active_voxels, 0);
    EXPECT_TRUE(grids["temperature"].active.empty());
}

TEST(VdbWrite, HalfFloatRoundTripWithinHalfPrecision) {
    const Grid g = test_grid();
    const std::string dir = scratch("half");
    io::VdbWriteOptions w;
    w.half_float = true;
    const Frame in = test_frame(g, 0.7f);
    io::write_vdb_frame(dir + "/h.vdb", g, in, w);
    const auto read = io::read_vdb_sequence(dir + "/h.vdb");
    EXPECT_TRUE(read.report.half_float);
    for (std::size_t i = 0; i < in.size(); ++i)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(read.sequence.frames[0][i][c], in[i][c], 1e-3f * 1.0f) << i;
}

TEST(VdbWrite, InvalidInputsFailCleanlyAndLeaveNoFile) {
    const Grid g = test_grid();
    const Frame f = test_frame(g, 0.0f);
    const std::string dir = scratch("write_invalid");
    const std::string out = dir + "/x.vdb";
    io::VdbWriteOptions w;
    expect_error_containing([&] { io::write_vdb_frame(out, g, Frame(3), w); }, "voxels");
    Frame nan = f;
    nan[5].y = std::nanf("");
    expect_error_containing([&] { io::write_vdb_frame(out, g, nan, w); }, "finite");
    Grid bad = g;
    bad.voxel_size = 0.0;
    expect_error_containing([&] { io::write_vdb_frame(out, bad, f, w); }, "voxel size");
    w.tolerance = -1.0f;
    expect_error_containing([&] { io::write_vdb_frame(out, g, f, w); }, "tolerance");
    w = {};
    w.grid_name = "";
    expect_error_containing([&] { io::write_vdb_frame(out, g, f, w); }, "grid name");
    w = {};
    w.fps = 0.0;
    expect_error_containing([&] { io::write_vdb_frame(out, g, f, w); }, "frame rate");
    w = {};
    w.loop_length = 4;
    w.frame_index = 4;
    expect_error_containing([&] { io::write_vdb_frame(out, g, f, w); }, "outside the loop");
    w = {};
    expect_error_containing([&] { io::write_vdb_frame(dir + "/no/such/dir/x.vdb", g, f, w); }, "x.vdb");
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(VdbDomainText, ParsesRulesAndBoxes) {
    VdbReadOptions o;
    io::parse_vdb_domain("active", o);
    EXPECT_EQ(o.domain, VdbDomainRule::active_union);
    io::parse_vdb_domain("resolution", o);
    EXPECT_EQ(o.domain, VdbDomainRule::base_resolution);
    io::parse_vdb_domain("auto", o);
    EXPECT_EQ(o.domain, VdbDomainRule::automatic);
    io::parse_vdb_domain("-2,0,3,10,11,12", o);
    EXPECT_EQ(o.domain, VdbDomainRule::user_box);
    EXPECT_EQ(o.box.min, glm::ivec3(-2, 0, 3));
    EXPECT_EQ(o.box.max, glm::ivec3(10, 11, 12));
    expect_error_containing([&] { io::parse_vdb_domain("1,2,3", o); }, "six integers");
    expect_error_containing([&] { io::parse_vdb_domain("1,2,3,4,5,x", o); }, "six integers");
    expect_error_containing([&] { io::parse_vdb_domain("bounds", o); }, "'bounds'");
    expect_error_containing([&] { io::parse_vdb_domain("5,5,5,4,9,9", o); }, "empty");
}

// ---- damaged files: every size OpenVDB would allocate from is checked before it parses ----

namespace {

// A small valid file with offsets (io::File) holding a vec3s and a float grid with metadata.
std::string write_checked_file(const std::string& dir) {
    auto vel = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    vel->setName("vel");
    vel->insertMeta("frame_rate", openvdb::DoubleMetadata(24.0));
    auto acc = vel->getAccessor();
    for (int k = 0; k < 12; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 10; ++i) acc.setValue(openvdb::Coord(i, j, k), openvdb::Vec3s(0.1f * i, 0.2f * j, 1.0f));
    auto density = openvdb::FloatGrid::create(0.0f);
    density->setName("density");
    density->tree().setValue(openvdb::Coord(3, 3, 3), 1.0f);
    const std::string path = dir + "/good_0001.vdb";
    write_raw(path, {vel, density});
    return path;
}

std::string bytes_of(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

// The file with the uint32 length before the first occurrence of `text` set to `length`.
std::string with_length_before(const std::string& bytes, const std::string& text, std::uint32_t length) {
    std::string out = bytes;
    const std::size_t at = out.find(text);
    EXPECT_NE(at, std::string::npos) << text;
    EXPECT_GE(at, 4u);
    std::memcpy(&out[at - 4], &length, 4);
    return out;
}

}  // namespace

TEST(VdbCheck, RefusesSizesTheFileCannotBackBeforeOpenVdbParses) {
    const std::string dir = scratch("check");
    const std::string good = write_checked_file(dir), bytes = bytes_of(good);
    EXPECT_EQ(io::list_vdb_grids(good).size(), 2u);

    // A metadata name of 2 GiB (OpenVDB's readString allocates it first).
    expect_error_containing([&] { io::list_vdb_grids(write_bytes(dir + "/name.vdb", with_length_before(bytes, "frame_rate", 0x7fffffffu))); },
                            "OpenVDB could not read the file (before it parsed it: grid 'vel''s metadata entry");
    expect_error_containing([&] { io::list_vdb_grids(dir + "/name.vdb"); }, "claims 2147483647 bytes");
    // A grid type name of 4 GiB in a descriptor.
    expect_error_containing(
        [&] { io::read_vdb_sequence(write_bytes(dir + "/type.vdb", with_length_before(bytes, "Tree_vec3s_5_4_3", 0xffffffffu))); },
        "grid descriptor 0's type claims 4294967295 bytes");
    // A fixed-size metadata value of another size puts OpenVDB's stream out of step.
    {
        std::string b = bytes;
        const std::size_t at = b.find("double", b.find("frame_rate"));
        ASSERT_NE(at, std::string::npos);
        const std::uint32_t size = 4000;
        std::memcpy(&b[at + 6], &size, 4);
        expect_error_containing([&] { io::list_vdb_grids(write_bytes(dir + "/meta.vdb", b)); },
                                "'frame_rate' of type double has a value of 4000 bytes, not 8");
    }
    // Every cut of the file is refused by the check or read: never a size past its end.
    for (std::size_t keep : {std::size_t(30), bytes.size() / 3, bytes.size() / 2, bytes.size() - 40, bytes.size() - 1}) {
        const std::string cut = write_bytes(dir + "/cut_0001.vdb", bytes.substr(0, keep));
        try {
            io::read_vdb_sequence(cut);
            ADD_FAILURE() << "a file cut to " << keep << " bytes was read";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("OpenVDB could not read the file"), std::string::npos) << e.what();
        }
    }
}

TEST(VdbCheck, TheKeptCrashInputsAreRefusedByTheCheck) {
    for (const char* name : {"blosc-from-stream-huge-new.vdb", "metamap-readmeta-4GiB.vdb", "delayed-load-table-short-assert.vdb",
                             "root-tile-state-not-bool.vdb", "leaf-mask-differs-blosc-522MB.vdb",
                             "half-float-flag-from-metadata.vdb"}) {
        const std::string path = std::string(LOOPFIELD_SOURCE_DIR) + "/tests/fuzz/regressions/vdb/" + name;
        expect_error_containing([&] { io::list_vdb_grids(path); }, "(before it parsed it: ");
        expect_error_containing([&] { io::read_vdb_sequence(path); }, "(before it parsed it: ");
    }
}

namespace {

// A density-like channel: >= 0, zero on part of the grid.
ScalarFrame test_density(const Grid& g, float phase) {
    ScalarFrame d(g.voxel_count());
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x)
                d[g.index(x, y, z)] = std::max(0.0f, std::sin(0.7f * float(x + y) + phase)) * float(z);
    return d;
}

}  // namespace

TEST(VdbChannels, ScalarGridsRoundTripBesideTheVelocityAndFillGapsLikeIt) {
    const Grid g = test_grid();
    const std::string dir = scratch("channels");
    io::VdbWriteOptions w;
    for (int n : {1, 2, 4}) {  // frame 3 missing
        const ScalarFrame density = test_density(g, float(n)), flame(g.voxel_count(), float(n));
        io::write_vdb_frame(dir + "/c_000" + std::to_string(n) + ".vdb", g, test_frame(g, float(n)), w,
                            {{"density", &density}, {"flame", &flame}});
    }
    VdbReadOptions o;
    o.fill_gaps = true;
    io::VdbFrameSource velocity(dir, o);
    ASSERT_EQ(velocity.frame_count(), 4);
    const auto density = velocity.scalar_channel("density");
    const auto flame = velocity.scalar_channel("flame");
    EXPECT_EQ(density->name(), "density");
    EXPECT_EQ(density->grid(), velocity.grid());
    EXPECT_EQ(*density->load(0), test_density(g, 1.0f));  // stored exactly, zeros as the background
    EXPECT_EQ(*density->load(3), test_density(g, 4.0f));
    const ScalarFrame filled = *flame->load(2);           // frame 3: halfway between frames 2 and 4
    for (float v : filled) ASSERT_FLOAT_EQ(v, 3.0f);
    const auto raw = read_raw(dir + "/c_0001.vdb", "density");
    EXPECT_EQ(raw->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(raw->metaValue<openvdb::Vec3i>("file_base_resolution"), openvdb::Vec3i(7, 5, 9));

    expect_error_containing([&] { velocity.scalar_channel("temperature"); },
                            "no grid named 'temperature' to loop; the file has vel (vec3s, unknown), density (float, fog "
                            "volume), flame (float, fog volume)");
    expect_error_containing([&] { velocity.scalar_channel("vel"); }, "grid 'vel' holds vec3s values; a looped channel "
                                                                     "must be a float grid");
    const ScalarFrame d = test_density(g, 0.0f);
    expect_error_containing([&] { io::write_vdb_frame(dir + "/x.vdb", g, test_frame(g, 0.0f), w, {{"vel", &d}}); },
                            "scalar grid 'vel' has the velocity grid's name");
    expect_error_containing([&] { io::write_vdb_frame(dir + "/x.vdb", g, test_frame(g, 0.0f), w, {{"a", &d}, {"a", &d}}); },
                            "two scalar grids are named 'a'");
    EXPECT_FALSE(fs::exists(dir + "/x.vdb"));
}

TEST(VdbChannels, AChannelMissingFromALaterFileIsNamedWithTheFile) {
    const Grid g = test_grid();
    const std::string dir = scratch("channel_gone");
    const ScalarFrame density = test_density(g, 0.0f);
    io::write_vdb_frame(dir + "/c_0001.vdb", g, test_frame(g, 0.0f), {}, {{"density", &density}});
    io::write_vdb_frame(dir + "/c_0002.vdb", g, test_frame(g, 1.0f), {});
    io::VdbFrameSource velocity(dir);
    const auto channel = velocity.scalar_channel("density");
    expect_error_containing([&] { channel->load(1); }, "c_0002.vdb: no grid named 'density' to loop; the file has vel");
}

TEST(VdbSequenceWriter, CommitsAllFramesAtOnceAndAnAbandonedLoopLeavesNothing) {
    const Grid g = test_grid();
    const std::string dir = scratch("sequence") + "/loop";
    const ScalarFrame density = test_density(g, 0.0f);
    {
        io::VdbSequenceWriter older(dir, g, {});
        for (int t = 0; t < 5; ++t) older.add(t, test_frame(g, float(t)), {}, {});
        older.commit();
    }
    fs::path unrelated = fs::path(dir) / "notes.txt";
    std::ofstream(unrelated) << "kept";
    {
        io::VdbSequenceWriter abandoned(dir, g, {});
        abandoned.add(0, test_frame(g, 9.0f), {"density"}, {&density});
        // destroyed without commit: a cancelled bake
    }
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(fs::path(dir).parent_path())) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"loop"}) << "no staging directory is left beside the loop";
    {
        io::VdbSequenceWriter never(dir + "_never", g, {});
        never.add(0, test_frame(g, 0.0f), {}, {});
    }
    EXPECT_FALSE(fs::exists(dir + "_never")) << "an abandoned loop makes no directory";
    const fs::path made = fs::path(dir).parent_path() / "made";
    {
        io::VdbSequenceWriter nested((made / "for" / "loop").string(), g, {});
        nested.add(0, test_frame(g, 0.0f), {}, {});
    }
    EXPECT_FALSE(fs::exists(made)) << "an abandoned loop removes the parent directories it made";
    EXPECT_EQ(*io::VdbFrameSource(dir + "/loop.0000.vdb").load(0), test_frame(g, 0.0f)) << "the older loop is untouched";

    io::VdbWriteOptions w;
    w.loop_length = 3;
    io::VdbSequenceWriter shorter(dir, g, w);
    for (int t = 0; t < 3; ++t) shorter.add(t, test_frame(g, float(10 + t)), {"density"}, {&density});
    expect_error_containing([&] { shorter.add(5, test_frame(g, 0.0f), {}, {}); }, "frame 5 added; the next is 3");
    const std::vector<std::string> paths = shorter.commit();
    ASSERT_EQ(paths.size(), 3u);
    EXPECT_EQ(paths[2], (fs::path(dir) / "loop.0002.vdb").string());
    EXPECT_FALSE(fs::exists(fs::path(dir) / "loop.0003.vdb")) << "the longer older loop's frames are gone";
    EXPECT_TRUE(fs::exists(unrelated));
    io::VdbFrameSource read(dir);
    ASSERT_EQ(read.frame_count(), 3);
    EXPECT_EQ(*read.load(1), test_frame(g, 11.0f));
    EXPECT_EQ(read_raw(paths[1], "vel")->metaValue<int32_t>("frame_index"), 1);
    EXPECT_EQ(*read.scalar_channel("density")->load(2), density);
    expect_error_containing([&] { io::VdbSequenceWriter(unrelated.string(), g, {}); }, "is a file, not a directory");
}

TEST(VdbUnits, AMantaflowVelocityIsScaledToWorldUnitsPerSecond) {
    const Grid g = test_grid();
    const std::string dir = scratch("units");
    io::write_vdb_frame(dir + "/u_0001.vdb", g, test_frame(g, 1.0f), {});
    io::VdbFrameSource own(dir);  // loopfield's files carry no file_voxel_size: world units, as stored
    EXPECT_EQ(own.report().velocity_unit, io::VdbVelocityUnit::world_per_second);
    EXPECT_EQ(*own.load(0), test_frame(g, 1.0f));

    VdbReadOptions o;
    o.velocity_unit = io::VdbVelocityUnit::mantaflow;
    o.mantaflow_time_scale = 0.5;
    io::VdbFrameSource converted(dir, o);
    const float scale = float(2.5 * g.voxel_size * 0.5);
    EXPECT_FLOAT_EQ(float(converted.report().velocity_scale), scale);
    EXPECT_NE(converted.report().describe().find("x 2.5 x voxel size x time scale 0.5"), std::string::npos)
        << converted.report().describe();
    const Frame in = test_frame(g, 1.0f), out = *converted.load(0);
    for (std::size_t i = 0; i < in.size(); ++i) ASSERT_EQ(out[i], in[i] * scale);
    o.mantaflow_time_scale = 0.0;
    expect_error_containing([&] { io::VdbFrameSource(dir, o); }, "Mantaflow time scale 0 must be > 0");
    EXPECT_EQ(io::parse_vdb_velocity_unit("mantaflow"), io::VdbVelocityUnit::mantaflow);
    expect_error_containing([] { io::parse_vdb_velocity_unit("knots"); }, "'knots' is not one of auto, world, mantaflow");
}

TEST(VdbUnits, BlendersFireCacheIsReadInMantaflowUnits) {
    if (!fs::exists(kFireDir)) GTEST_SKIP() << "Blender fire cache not found in " << kFireDir;
    VdbReadOptions o;
    o.fill_gaps = true;
    io::VdbFrameSource automatic(kFireDir, o);
    EXPECT_EQ(automatic.report().velocity_unit, io::VdbVelocityUnit::mantaflow);
    EXPECT_NE(automatic.report().describe().find("Blender's fluid cache: file_voxel_size metadata"), std::string::npos);
    o.velocity_unit = io::VdbVelocityUnit::world_per_second;
    io::VdbFrameSource stored(kFireDir, o);
    const float scale = float(2.5 * stored.grid().voxel_size);
    EXPECT_FLOAT_EQ(float(automatic.report().velocity_scale), scale);
    const Frame a = *automatic.load(4), s = *stored.load(4);
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], s[i] * scale);
    const auto flame = automatic.scalar_channel("flame");  // the fire's own scalar grids are channels
    EXPECT_GT(*std::max_element(flame->load(4)->begin(), flame->load(4)->end()), 0.0f);
}
