// loopfield CLI — animated GIFs through giflib (Debian's libgif), with a fixed 256-colour palette.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "canvas.hpp"

namespace loopfield::cli {

/// Maps RGB to the nearest of a fixed palette's colours (squared RGB distance), through a 64^3 table
/// of 6-bit colour cells filled as they are first met.
class Quantizer {
public:
    explicit Quantizer(std::vector<Rgb> palette);  // 2 to 256 colours
    const std::vector<Rgb>& palette() const { return palette_; }
    std::uint8_t index(const unsigned char* rgb);
    /// The canvas as palette indices, row by row.
    void quantize(const Canvas& canvas, std::vector<std::uint8_t>& indices);

private:
    std::vector<Rgb> palette_;
    std::vector<std::uint16_t> cells_;  // 0xffff: not yet computed
};

/// Makes frame k (0 <= k < frame_count) as width x height palette indices, row by row.
using GifFrameMaker = std::function<void(int k, std::vector<std::uint8_t>& indices)>;

/// Writes an animated GIF89a that loops forever (NETSCAPE2.0 block), every frame shown for
/// `delay_cs` hundredths of a second (graphics control extension), one global colour map of the
/// palette (padded to 256 entries). Written through a temporary file renamed into place; throws
/// Error naming the file and giflib's message.
void write_gif(const std::string& path, int width, int height, const std::vector<Rgb>& palette, int frame_count,
               int delay_cs, const GifFrameMaker& frame);

}  // namespace loopfield::cli
