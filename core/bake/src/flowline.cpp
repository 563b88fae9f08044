#include "loopfield/flowline.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"

namespace loopfield {

void FlowLine::validate() const {
    if (points.size() < 2)
        throw Error("flow line: has " + std::to_string(points.size()) + " point(s), needs at least 2");
    for (std::size_t i = 0; i < points.size(); ++i)
        for (int a = 0; a < 3; ++a)
            if (!std::isfinite(points[i][a]))
                throw Error("flow line: point " + std::to_string(i) + " is not finite");
    const double total = length();
    if (!(total > 0.0)) throw Error("flow line: has zero length (all points coincide)");
    if (!std::isfinite(total)) throw Error("flow line: its length overflows (points too far apart)");
}

double FlowLine::length() const {
    double total = 0.0;
    for (std::size_t i = 1; i < points.size(); ++i) total += glm::distance(points[i - 1], points[i]);
    return total;
}

namespace {

// The points at arc lengths `arcs` (ascending) along the line; with `exact_end`, the last one is
// the line's last point exactly, free of rounding.
std::vector<glm::dvec3> points_at_arcs(const FlowLine& line, const std::vector<double>& arcs, bool exact_end) {
    std::vector<glm::dvec3> out;
    out.reserve(arcs.size());
    std::size_t segment = 0;
    double segment_start = 0.0;  // arc length at points[segment]
    for (std::size_t k = 0; k < arcs.size(); ++k) {
        const double s = arcs[k];
        if (exact_end && k + 1 == arcs.size()) {
            out.push_back(line.points.back());
            break;
        }
        // Advance to the segment holding arc length s; zero-length segments are skipped.
        for (;;) {
            const double len = glm::distance(line.points[segment], line.points[segment + 1]);
            if (s <= segment_start + len || segment + 2 == line.points.size()) {
                const double f = len > 0.0 ? std::clamp((s - segment_start) / len, 0.0, 1.0) : 0.0;
                out.push_back(line.points[segment] + f * (line.points[segment + 1] - line.points[segment]));
                break;
            }
            segment_start += len;
            ++segment;
        }
    }
    return out;
}

}  // namespace

std::vector<glm::dvec3> points_along(const FlowLine& line, int n) {
    line.validate();
    if (n < 1) throw Error("blocks: count is " + std::to_string(n) + ", must be at least 1");
    const double total = line.length();
    std::vector<double> arcs(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) arcs[std::size_t(k)] = n == 1 ? 0.5 * total : total * double(k) / double(n - 1);
    return points_at_arcs(line, arcs, n > 1);
}

std::vector<glm::dvec3> points_at(const FlowLine& line, const std::vector<double>& fractions) {
    line.validate();
    for (std::size_t k = 0; k < fractions.size(); ++k)
        if (!(fractions[k] >= (k ? fractions[k - 1] : 0.0) && fractions[k] <= 1.0))
            throw Error("blocks: position " + std::to_string(k) + " is " + std::to_string(fractions[k]) +
                        ", positions must be ascending fractions of the line's length in [0, 1]");
    const double total = line.length();
    std::vector<double> arcs(fractions.size());
    for (std::size_t k = 0; k < fractions.size(); ++k) arcs[k] = total * fractions[k];
    return points_at_arcs(line, arcs, false);
}

std::vector<Block> place_blocks(const Grid& grid, const FlowLine& line, int count, int block_size,
                                const std::vector<double>& positions) {
    grid.validate();
    if (block_size < 1) throw Error("blocks: size is " + std::to_string(block_size) + " voxels, must be at least 1");
    if (!positions.empty() && positions.size() != std::size_t(count))
        throw Error("blocks: " + std::to_string(positions.size()) + " positions for " + std::to_string(count) +
                    " blocks");
    const std::vector<glm::dvec3> centers = positions.empty() ? points_along(line, count) : points_at(line, positions);
    std::vector<Block> blocks;
    blocks.reserve(centers.size());
    bool any_inside = false;
    for (const glm::dvec3& c : centers) {
        Block b;
        b.center = c;
        const glm::dvec3 u = grid.continuous_index(c);
        for (int a = 0; a < 3; ++a) {
            const double first = std::floor(u[a] - (block_size - 1) / 2.0 + 0.5);
            // Clip in double first: a far-away centre must not overflow int.
            const double lo = std::clamp(first, 0.0, double(grid.dims[a]));
            const double hi = std::clamp(first + block_size, 0.0, double(grid.dims[a]));
            b.begin[a] = int(lo);
            b.end[a] = int(hi);
        }
        any_inside = any_inside || !b.empty();
        blocks.push_back(b);
    }
    if (!any_inside)
        throw Error("blocks: all " + std::to_string(count) + " blocks of " + std::to_string(block_size) +
                    " voxels lie outside the grid (" + describe(grid) + "); check the flow line's coordinates");
    return blocks;
}

}  // namespace loopfield
