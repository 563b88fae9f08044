#include "loopfield/choose.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "loopfield/error.hpp"

namespace loopfield {

AutoFlowLine pick_flowline(FrameSource& frames, int first, int count, int blocks) {
    const Grid& g = frames.grid();
    if (count < 1 || first < 0 || first + count > frames.frame_count())
        throw Error("flowline auto: frames [" + std::to_string(first) + ", " + std::to_string(first + count) +
                    ") are not inside the input's " + std::to_string(frames.frame_count()));
    const glm::ivec3 d = g.dims;
    std::vector<double> energy(g.voxel_count(), 0.0);
    for (int i = first; i < first + count; ++i) {
        const std::shared_ptr<const Frame> f = frames.load(i);
        validate_frame(g, *f, "input frame " + std::to_string(i));
        for (std::size_t v = 0; v < f->size(); ++v) energy[v] += double(glm::dot((*f)[v], (*f)[v]));
    }

    std::vector<double> layer_energy(std::size_t(d.z), 0.0);
    std::vector<glm::dvec2> centroid(std::size_t(d.z), glm::dvec2(0.5 * (d.x - 1), 0.5 * (d.y - 1)));
    for (int z = 0; z < d.z; ++z) {
        glm::dvec2 sum(0.0);
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                const double w = energy[g.index(x, y, z)];
                layer_energy[std::size_t(z)] += w;
                sum += w * glm::dvec2(x, y);
            }
        if (layer_energy[std::size_t(z)] > 0) centroid[std::size_t(z)] = sum / layer_energy[std::size_t(z)];
    }
    const double busiest = *std::max_element(layer_energy.begin(), layer_energy.end());
    if (!(busiest > 0)) throw Error("flowline auto: the input frames hold no motion to follow");
    int z0 = 0, z1 = d.z - 1;
    while (layer_energy[std::size_t(z0)] < 0.05 * busiest) ++z0;
    while (layer_energy[std::size_t(z1)] < 0.05 * busiest) --z1;

    // Smooth the centroids over 9 layers (fewer at the ends of the range).
    std::vector<glm::dvec2> smooth(centroid);
    for (int z = z0; z <= z1; ++z) {
        glm::dvec2 s(0.0);
        int count = 0;
        for (int k = std::max(z0, z - 4); k <= std::min(z1, z + 4); ++k, ++count) s += centroid[std::size_t(k)];
        smooth[std::size_t(z)] = s / double(count);
    }

    AutoFlowLine out;
    const int points = std::min(9, z1 - z0 + 1);
    for (int i = 0; i < std::max(points, 2); ++i) {
        const int z = points > 1 ? z0 + int(std::lround(double(i) * (z1 - z0) / double(points - 1))) : z0 + i;
        const glm::dvec2 c = smooth[std::size_t(std::min(z, d.z - 1))];
        out.line.points.push_back(g.origin + (glm::dvec3(c.x, c.y, std::min(z, d.z - 1)) + 0.5) * g.voxel_size);
    }
    if (out.line.points.front() == out.line.points.back()) out.line.points.back().z += g.voxel_size;

    // Radius (in voxels, square) holding 90 % of each layer's energy around its centroid.
    std::vector<double> radii;
    std::vector<std::pair<double, double>> by_distance;
    for (int z = z0; z <= z1; ++z) {
        by_distance.clear();
        const glm::dvec2 c = smooth[std::size_t(z)];
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x)
                by_distance.emplace_back(std::max(std::abs(x - c.x), std::abs(y - c.y)), energy[g.index(x, y, z)]);
        std::sort(by_distance.begin(), by_distance.end());
        double acc = 0.0;
        for (const auto& [r, w] : by_distance) {
            acc += w;
            if (acc >= 0.9 * layer_energy[std::size_t(z)]) {
                radii.push_back(r);
                break;
            }
        }
    }
    std::sort(radii.begin(), radii.end());
    const double r75 = radii.empty() ? 1.0 : radii[std::min(radii.size() - 1, std::size_t(0.75 * double(radii.size())))];
    out.block_size = std::clamp(int(std::ceil(2.0 * r75)) + 1, 4, std::max(4, std::min(d.x, d.y)));

    std::vector<bool> covered(g.voxel_count(), false);
    for (const Block& b : place_blocks(g, out.line, blocks, out.block_size))
        for (int z = b.begin.z; z < b.end.z; ++z)
            for (int y = b.begin.y; y < b.end.y; ++y)
                for (int x = b.begin.x; x < b.end.x; ++x) covered[g.index(x, y, z)] = true;
    double inside = 0.0, total = 0.0;
    for (std::size_t v = 0; v < energy.size(); ++v) {
        total += energy[v];
        if (covered[v]) inside += energy[v];
    }
    out.energy_covered = inside / total;
    return out;
}

}  // namespace loopfield
