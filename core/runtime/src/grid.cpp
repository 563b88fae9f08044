#include "loopfield/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>

#include "finite.hpp"
#include "loopfield/error.hpp"

namespace loopfield {

std::string describe(const Grid& g) {
    std::ostringstream s;
    s << g.dims.x << " x " << g.dims.y << " x " << g.dims.z << " voxels, origin (" << g.origin.x << ", "
      << g.origin.y << ", " << g.origin.z << "), voxel size " << g.voxel_size;
    return s.str();
}

void Grid::validate() const {
    const char* axis[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
        if (dims[a] < 1)
            throw Error("grid: dimension " + std::string(axis[a]) + " is " + std::to_string(dims[a]) +
                        ", must be at least 1");
        if (!std::isfinite(origin[a]))
            throw Error("grid: origin." + std::string(axis[a]) + " is not finite");
    }
    if (!(std::isfinite(voxel_size) && voxel_size > 0.0)) {
        std::ostringstream s;
        s << "grid: voxel size is " << voxel_size << ", must be finite and > 0";
        throw Error(s.str());
    }
    // Sampling works in floats: the domain's corners and 1 / h must be finite floats too.
    constexpr double world_limit = 1e30;
    for (int a = 0; a < 3; ++a) {
        const double far = origin[a] + double(dims[a]) * voxel_size;
        if (!(std::abs(origin[a]) <= world_limit && std::abs(far) <= world_limit && 1.0 / voxel_size <= world_limit)) {
            std::ostringstream s;
            s << "grid: the domain along " << axis[a] << " runs from " << origin[a] << " to " << far << " (voxel size "
              << voxel_size << "); world coordinates and 1 / voxel size must stay within 1e30";
            throw Error(s.str());
        }
    }
    // Three floats per voxel must be addressable; refuse grids whose byte size overflows.
    const double voxels = double(dims.x) * double(dims.y) * double(dims.z);
    if (voxels * 3.0 * sizeof(float) > double(std::numeric_limits<std::ptrdiff_t>::max()))
        throw Error("grid: " + describe(*this) + " is too large to address");
}

void validate_frame(const Grid& grid, const Frame& frame, const std::string& what) {
    if (frame.size() != grid.voxel_count())
        throw Error(what + ": has " + std::to_string(frame.size()) + " voxels, the grid has " +
                    std::to_string(grid.voxel_count()) + " (" + describe(grid) + ")");
    // Tested a chunk at a time; the first bad voxel is looked for only in the first bad chunk.
    const float* values = frame.empty() ? nullptr : &frame[0].x;
    const std::size_t count = 3 * frame.size(), chunk = 3 * 1024;
    std::size_t bad_chunk = 0;
    while (bad_chunk < count && detail::all_finite(values + bad_chunk, std::min(chunk, count - bad_chunk))) bad_chunk += chunk;
    for (std::size_t i = bad_chunk / 3; i < frame.size(); ++i) {
        const glm::vec3& v = frame[i];
        if (std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) continue;
        const std::size_t nx = std::size_t(grid.dims.x), ny = std::size_t(grid.dims.y);
        const int c = !std::isfinite(v.x) ? 0 : !std::isfinite(v.y) ? 1 : 2;
        const char* comp[3] = {"vx", "vy", "vz"};
        std::ostringstream s;
        s << what << ": voxel (" << i % nx << ", " << (i / nx) % ny << ", " << i / (nx * ny) << ") has "
          << comp[c] << " = " << v[c] << "; velocities must be finite";
        throw Error(s.str());
    }
}

void Sequence::validate() const {
    grid.validate();
    if (!(std::isfinite(fps) && fps > 0.0))
        throw Error("sequence: frame rate is " + std::to_string(fps) + ", must be finite and > 0");
    for (std::size_t f = 0; f < frames.size(); ++f) validate_frame(grid, frames[f], "frame " + std::to_string(f));
}

SequenceSource::SequenceSource(const Sequence& sequence)
    : sequence_(std::shared_ptr<const Sequence>{}, &sequence) {}  // non-owning: the caller keeps it alive

SequenceSource::SequenceSource(Sequence&& sequence) : sequence_(std::make_shared<const Sequence>(std::move(sequence))) {}

std::shared_ptr<const Frame> SequenceSource::load(int index) {
    if (index < 0 || index >= frame_count())
        throw Error("input frame " + std::to_string(index) + " requested, the sequence has " +
                    std::to_string(frame_count()) + " frames");
    return std::shared_ptr<const Frame>(sequence_, &sequence_->frames[std::size_t(index)]);
}

FrameRange::FrameRange(FrameSource& source, int first, int count) : source_(&source), first_(first), count_(count) {
    if (first < 0 || count < 1 || count > source.frame_count() - first)
        throw Error("frames [" + std::to_string(first) + ", " + std::to_string(std::int64_t(first) + count) +
                    ") are outside the " + std::to_string(source.frame_count()) + " frames");
}

std::shared_ptr<const Frame> FrameRange::load(int index) {
    if (index < 0 || index >= count_)
        throw Error("frame " + std::to_string(index) + " requested, the range has " + std::to_string(count_) + " frames");
    return source_->load(first_ + index);
}

}  // namespace loopfield
