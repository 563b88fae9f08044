// loopfield — encoding a loop's frames into a compressed Field (codec.hpp says how).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"
#include "loopfield/grid.hpp"

namespace loopfield {

/// Encodes a loop streamed one frame at a time (frames 0 .. K-1 in order). Memory is
/// bounded by one frame group of dense frames plus the compressed output. Not
/// thread-safe (one thread drives it; it encodes with options.threads internally).
///
/// The tolerance is relative to the loop's largest speed, which a stream knows only at
/// its end: each group is encoded against the largest speed seen so far, which is never
/// above the final one, so the bound holds (encode_field knows the maximum up front).
class FieldEncoder {
public:
    /// Throws Error on an invalid grid, K < 1, fps not finite and > 0, invalid options,
    /// or provenance that is not a JSON object.
    FieldEncoder(const Grid& grid, int frame_count, double fps, const EncodeOptions& options,
                 const std::string& provenance_json = "{}");
    ~FieldEncoder();
    FieldEncoder(const FieldEncoder&) = delete;
    FieldEncoder& operator=(const FieldEncoder&) = delete;

    /// Adds the next frame. Throws Error on a size mismatch, NaN or Inf (naming the
    /// frame and voxel), or more than K frames.
    void add_frame(const Frame& frame);
    void add_frame(const glm::vec3* voxels, std::size_t voxel_count);
    int frames_added() const;
    /// Throws Error unless exactly K frames were added. The encoder is spent afterwards.
    std::shared_ptr<const Field> finish();

    struct Impl;

private:
    friend std::shared_ptr<const Field> encode_field(const Grid&, double, const std::vector<Frame>&,
                                                     const EncodeOptions&, const std::string&);
    std::unique_ptr<Impl> impl_;
};

/// Encodes frames held in memory (K = frames.size()).
std::shared_ptr<const Field> encode_field(const Grid& grid, double fps, const std::vector<Frame>& frames,
                                          const EncodeOptions& options,
                                          const std::string& provenance_json = "{}");

}  // namespace loopfield
