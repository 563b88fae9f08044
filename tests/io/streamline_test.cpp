#include <cmath>

#include <glm/geometric.hpp>

#include "loopfield/io/box_frame.hpp"
#include "loopfield/io/streamline.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

Grid unit_box() {
    Grid g;
    g.dims = {20, 20, 20};
    g.origin = {-1, -1, -1};
    g.voxel_size = 0.1;
    return g;
}

TEST(Streamline, UniformFlowIsAStraightLineAcrossTheDomain) {
    const Grid g = unit_box();
    const auto line = io::trace_streamline([](const glm::dvec3&) { return glm::dvec3(3, 0, 0); }, {0, 0.2, 0}, g);
    ASSERT_GT(line.size(), 30u);
    EXPECT_LT(line.front().x, -0.9);  // traced upstream to the wall
    EXPECT_GT(line.back().x, 0.9);
    for (const glm::dvec3& p : line) {
        EXPECT_NEAR(p.y, 0.2, 1e-12);
        EXPECT_NEAR(p.z, 0.0, 1e-12);
    }
    EXPECT_NEAR(glm::length(line[1] - line[0]), 0.05, 1e-12);  // half a voxel per step
}

TEST(Streamline, RotationKeepsItsRadiusOnADenseFrame) {
    const Grid g = unit_box();
    Frame f(g.voxel_count());
    for (int z = 0; z < 20; ++z)
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < 20; ++x) {
                const glm::dvec3 p = g.voxel_center(x, y, z);
                f[g.index(x, y, z)] = {float(-p.y), float(p.x), 0.0f};
            }
    io::StreamlineOptions opt;
    opt.max_steps = 200;
    opt.backward = false;
    const auto line = io::trace_streamline([&](const glm::dvec3& p) { return glm::dvec3(io::sample_trilinear(g, f, p)); },
                                           {0.5, 0, 0.3}, g, opt);
    ASSERT_EQ(line.size(), 201u);
    for (const glm::dvec3& p : line) EXPECT_NEAR(std::hypot(p.x, p.y), 0.5, 1e-3);
}

TEST(Streamline, StopsWhereTheFlowStopsAndRefusesBadInput) {
    const Grid g = unit_box();
    const auto still = io::trace_streamline([](const glm::dvec3&) { return glm::dvec3(0); }, {0, 0, 0}, g);
    EXPECT_EQ(still.size(), 1u);
    auto v = [](const glm::dvec3&) { return glm::dvec3(1, 0, 0); };
    test::expect_error([&] { io::trace_streamline(v, {5, 0, 0}, g); }, {"outside the domain"});
    io::StreamlineOptions opt;
    opt.step_voxels = 0;
    test::expect_error([&] { io::trace_streamline(v, {0, 0, 0}, g, opt); }, {"step"});
}

}  // namespace
}  // namespace loopfield
