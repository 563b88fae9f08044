#include <cmath>

#include "loopfield/flowline.hpp"
#include "test_util.hpp"

using namespace loopfield;

TEST(FlowLine, PointsAtEqualArcLengthWithBothEnds) {
    // An L-shaped line of length 3 + 1 = 4.
    FlowLine line{{{0, 0, 0}, {3, 0, 0}, {3, 1, 0}}};
    const auto p = points_along(line, 5);  // every 1.0 of arc length
    ASSERT_EQ(p.size(), 5u);
    const glm::dvec3 expected[5] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {3, 1, 0}};
    for (int i = 0; i < 5; ++i) {
        EXPECT_NEAR(p[i].x, expected[i].x, 1e-12) << i;
        EXPECT_NEAR(p[i].y, expected[i].y, 1e-12) << i;
        EXPECT_NEAR(p[i].z, expected[i].z, 1e-12) << i;
    }
    const auto mid = points_along(line, 1);  // n = 1: halfway along, at arc length 2
    ASSERT_EQ(mid.size(), 1u);
    EXPECT_NEAR(mid[0].x, 2.0, 1e-12);
    const auto ends = points_along(line, 2);
    EXPECT_EQ(ends[0], glm::dvec3(0, 0, 0));
    EXPECT_EQ(ends[1], glm::dvec3(3, 1, 0));
}

TEST(FlowLine, SkipsZeroLengthSegments) {
    FlowLine line{{{0, 0, 0}, {0, 0, 0}, {0, 0, 2}, {0, 0, 2}, {0, 0, 4}}};
    const auto p = points_along(line, 3);
    EXPECT_NEAR(p[1].z, 2.0, 1e-12);
    EXPECT_EQ(p[2], glm::dvec3(0, 0, 4));
}

TEST(FlowLine, RefusesBadLines) {
    EXPECT_ERROR_WITH(points_along(FlowLine{{{1, 2, 3}}}, 3), "needs at least 2");
    EXPECT_ERROR_WITH(points_along(FlowLine{{{1, 2, 3}, {1, 2, 3}}}, 3), "zero length");
    EXPECT_ERROR_WITH(points_along(FlowLine{{{0, 0, 0}, {0, 0, 1}}}, 0), "count is 0");
    EXPECT_ERROR_WITH(points_along(FlowLine{{{0, 0, 0}, {0, std::nan(""), 1}}}, 2), "point 1 is not finite");
    // Finite points whose distance overflows: the centres would be NaN.
    EXPECT_ERROR_WITH(points_along(FlowLine{{{-1e308, 0, 0}, {1e308, 0, 0}}}, 2), "its length overflows");
}

TEST(Blocks, PlacementFollowsTheConvention) {
    Grid g;
    g.dims = {20, 20, 20};
    g.voxel_size = 0.5;
    g.origin = {-1.0, 0.0, 0.0};
    // Centre at voxel (4, 6, 8)'s centre: odd b is centred on it, even b starts half a voxel later.
    const glm::dvec3 c = g.voxel_center(4, 6, 8);
    FlowLine line{{c, c + glm::dvec3(0, 0, 1e-9)}};
    auto b3 = place_blocks(g, line, 1, 3);
    EXPECT_EQ(b3[0].begin, glm::ivec3(3, 5, 7));
    EXPECT_EQ(b3[0].end, glm::ivec3(6, 8, 10));
    auto b4 = place_blocks(g, line, 1, 4);  // floor(4 - 1.5 + 0.5) = 3
    EXPECT_EQ(b4[0].begin, glm::ivec3(3, 5, 7));
    EXPECT_EQ(b4[0].end, glm::ivec3(7, 9, 11));
    // A centre on a voxel face (u = 4.5): b = 4 gives floor(4.5 - 1.5 + 0.5) = 3.
    const glm::dvec3 face = g.origin + glm::dvec3(5.0, 5.0, 5.0) * g.voxel_size;
    FlowLine line2{{face, face + glm::dvec3(1e-9, 0, 0)}};
    auto f4 = place_blocks(g, line2, 1, 4);
    EXPECT_EQ(f4[0].begin, glm::ivec3(3, 3, 3));
    EXPECT_EQ(f4[0].voxel_count(), 64u);
}

TEST(Blocks, ClippedToTheGridAndEmptyOutside) {
    Grid g;
    g.dims = {8, 8, 8};
    FlowLine line{{{0.5, 0.5, 0.5}, {0.5, 0.5, 30.5}}};
    auto blocks = place_blocks(g, line, 4, 3);  // centres at z = 0.5, 10.5, 20.5, 30.5
    EXPECT_EQ(blocks[0].begin, glm::ivec3(0, 0, 0));
    EXPECT_EQ(blocks[0].end, glm::ivec3(2, 2, 2));  // -1..1 clipped to 0..1
    EXPECT_FALSE(blocks[0].empty());
    EXPECT_TRUE(blocks[1].empty());
    EXPECT_TRUE(blocks[3].empty());
    EXPECT_EQ(blocks.size(), 4u);  // empty blocks keep their index
}

TEST(Blocks, RefusesBadBlocks) {
    Grid g;
    g.dims = {8, 8, 8};
    FlowLine line{{{1, 1, 1}, {6, 6, 6}}};
    EXPECT_ERROR_WITH(place_blocks(g, line, 0, 4), "count is 0");
    EXPECT_ERROR_WITH(place_blocks(g, line, 3, 0), "size is 0 voxels");
    FlowLine far{{{100, 100, 100}, {200, 100, 100}}};
    EXPECT_ERROR_WITH(place_blocks(g, far, 3, 4), "all 3 blocks of 4 voxels lie outside the grid");
}
