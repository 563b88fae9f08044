#include <cmath>
#include <limits>

#include "loopfield/grid.hpp"
#include "test_util.hpp"

using namespace loopfield;

TEST(Grid, IndexIsXFastest) {
    Grid g;
    g.dims = {4, 3, 2};
    EXPECT_EQ(g.index(0, 0, 0), 0u);
    EXPECT_EQ(g.index(1, 0, 0), 1u);
    EXPECT_EQ(g.index(0, 1, 0), 4u);
    EXPECT_EQ(g.index(0, 0, 1), 12u);
    EXPECT_EQ(g.index(3, 2, 1), 23u);
    EXPECT_EQ(g.voxel_count(), 24u);
}

TEST(Grid, VoxelCentresAndContinuousIndex) {
    Grid g;
    g.dims = {10, 10, 10};
    g.origin = {1.0, -2.0, 0.5};
    g.voxel_size = 0.25;
    const glm::dvec3 c = g.voxel_center(2, 3, 4);
    EXPECT_DOUBLE_EQ(c.x, 1.0 + 2.5 * 0.25);
    EXPECT_DOUBLE_EQ(c.y, -2.0 + 3.5 * 0.25);
    EXPECT_DOUBLE_EQ(c.z, 0.5 + 4.5 * 0.25);
    const glm::dvec3 u = g.continuous_index(c);
    EXPECT_DOUBLE_EQ(u.x, 2.0);
    EXPECT_DOUBLE_EQ(u.y, 3.0);
    EXPECT_DOUBLE_EQ(u.z, 4.0);
    EXPECT_DOUBLE_EQ(g.bounds_max().x, 1.0 + 2.5);
}

TEST(Grid, RefusesBadGrids) {
    Grid g;
    g.dims = {4, 0, 4};
    EXPECT_ERROR_WITH(g.validate(), "dimension y is 0");
    g.dims = {4, 4, -1};
    EXPECT_ERROR_WITH(g.validate(), "dimension z is -1");
    g.dims = {4, 4, 4};
    g.voxel_size = 0.0;
    EXPECT_ERROR_WITH(g.validate(), "voxel size is 0");
    g.voxel_size = -1.0;
    EXPECT_ERROR_WITH(g.validate(), "voxel size is -1");
    g.voxel_size = std::numeric_limits<double>::infinity();
    EXPECT_ERROR_WITH(g.validate(), "must be finite and > 0");
    g.voxel_size = std::nan("");
    EXPECT_ERROR_WITH(g.validate(), "must be finite and > 0");
    g.voxel_size = 1.0;
    g.origin.y = std::nan("");
    EXPECT_ERROR_WITH(g.validate(), "origin.y is not finite");
    g.origin.y = 0.0;
    EXPECT_NO_THROW(g.validate());
    // Sampling works in floats: a subnormal voxel size (1 / h overflows) or a domain past float
    // range would turn points into NaN indices.
    g.voxel_size = 4e-309;
    EXPECT_ERROR_WITH(g.validate(), "1 / voxel size must stay within 1e30");
    g.voxel_size = 1.0;
    g.origin.x = -1e39;
    EXPECT_ERROR_WITH(g.validate(), "the domain along x runs from -1e+39");
}

TEST(Sequence, NamesTheFirstBadVoxelFarIntoALargeFrame) {
    // validate_frame tests whole chunks of voxels first: the message must still name the first
    // bad one, wherever it falls in its chunk.
    const Grid g{{50, 40, 3}, {0, 0, 0}, 1.0};
    Frame f(g.voxel_count(), glm::vec3(1.0f));
    EXPECT_NO_THROW(validate_frame(g, f, "frame"));
    f[g.index(49, 39, 2)].x = -std::numeric_limits<float>::infinity();
    EXPECT_ERROR_WITH(validate_frame(g, f, "frame"), "frame: voxel (49, 39, 2) has vx = -inf");
    f[g.index(7, 25, 1)].z = std::nanf("");
    f[g.index(8, 25, 1)].y = std::nanf("");
    EXPECT_ERROR_WITH(validate_frame(g, f, "frame"), "frame: voxel (7, 25, 1) has vz = nan");
    // The largest finite float is finite.
    Frame edge(g.voxel_count(), glm::vec3(std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                                          std::numeric_limits<float>::denorm_min()));
    EXPECT_NO_THROW(validate_frame(g, edge, "frame"));
}

TEST(Sequence, RefusesNaNInfAndWrongSizesNamingFrameAndVoxel) {
    Sequence s;
    s.grid.dims = {3, 2, 2};
    s.frames.assign(3, Frame(s.grid.voxel_count(), glm::vec3(0.0f)));
    EXPECT_NO_THROW(s.validate());
    s.frames[2][s.grid.index(1, 1, 1)].y = std::nanf("");
    EXPECT_ERROR_WITH(s.validate(), "frame 2: voxel (1, 1, 1) has vy = nan");
    s.frames[2][s.grid.index(1, 1, 1)].y = 0.0f;
    s.frames[1][s.grid.index(2, 0, 1)].z = std::numeric_limits<float>::infinity();
    EXPECT_ERROR_WITH(s.validate(), "frame 1: voxel (2, 0, 1) has vz = inf");
    s.frames[1][s.grid.index(2, 0, 1)].z = 0.0f;
    s.frames[0].pop_back();
    EXPECT_ERROR_WITH(s.validate(), "frame 0: has 11 voxels, the grid has 12");
    s.frames[0].push_back(glm::vec3(0.0f));
    s.fps = 0.0;
    EXPECT_ERROR_WITH(s.validate(), "frame rate");
}
