#include "gif.hpp"

#include <gif_lib.h>

#include <algorithm>
#include <ostream>

#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"

namespace loopfield::cli {
namespace {

int write_to_stream(GifFileType* gif, const GifByteType* data, int size) {
    auto* out = static_cast<std::ostream*>(gif->UserData);
    out->write(reinterpret_cast<const char*>(data), size);
    return *out ? size : 0;
}

// Owns the GifFileType; closes (and frees) it once.
struct GifFile {
    GifFileType* gif = nullptr;
    ~GifFile() {
        if (gif) EGifCloseFile(gif, nullptr);
    }
};

}  // namespace

Quantizer::Quantizer(std::vector<Rgb> palette) : palette_(std::move(palette)), cells_(64 * 64 * 64, 0xffff) {
    if (palette_.size() < 2 || palette_.size() > 256)
        throw Error("quantizer: " + std::to_string(palette_.size()) + " colours, a GIF palette holds 2 to 256");
}

std::uint8_t Quantizer::index(const unsigned char* rgb) {
    const std::size_t cell = std::size_t(rgb[0] >> 2) << 12 | std::size_t(rgb[1] >> 2) << 6 | std::size_t(rgb[2] >> 2);
    std::uint16_t& c = cells_[cell];
    if (c == 0xffff) {
        // The cell's centre against every colour.
        const int r = (rgb[0] & ~3) + 2, g = (rgb[1] & ~3) + 2, b = (rgb[2] & ~3) + 2;
        int best = 0, best_d = 1 << 30;
        for (std::size_t i = 0; i < palette_.size(); ++i) {
            const int dr = r - palette_[i][0], dg = g - palette_[i][1], db = b - palette_[i][2];
            const int d = dr * dr + dg * dg + db * db;
            if (d < best_d) best_d = d, best = int(i);
        }
        c = std::uint16_t(best);
    }
    return std::uint8_t(c);
}

void Quantizer::quantize(const Canvas& canvas, std::vector<std::uint8_t>& indices) {
    indices.resize(std::size_t(canvas.width()) * std::size_t(canvas.height()));
    const unsigned char* p = canvas.data();
    for (std::size_t i = 0; i < indices.size(); ++i, p += 3) indices[i] = index(p);
}

void write_gif(const std::string& path, int width, int height, const std::vector<Rgb>& palette, int frame_count,
               int delay_cs, const GifFrameMaker& frame) {
    if (width < 1 || height < 1 || width > 65535 || height > 65535)
        throw Error(path + ": a GIF of " + std::to_string(width) + " x " + std::to_string(height) + " pixels cannot be");
    if (frame_count < 1) throw Error(path + ": a GIF needs at least one frame");
    if (palette.empty() || palette.size() > 256) throw Error(path + ": a GIF palette holds 1 to 256 colours");
    write_file_atomically(path, [&](std::ostream& out) {
        int error = 0;
        GifFile file;
        auto check = [&](int rc, const char* what) {
            if (rc == GIF_OK) return;
            const int code = file.gif ? file.gif->Error : error;
            const char* message = GifErrorString(code);
            throw Error(path + ": " + what + " failed: " + (message ? message : "giflib error " + std::to_string(code)));
        };
        file.gif = EGifOpen(&out, write_to_stream, &error);
        if (!file.gif) check(GIF_ERROR, "opening the GIF writer");
        EGifSetGifVersion(file.gif, true);  // GIF89a: the loop and delay extensions

        ColorMapObject* map = GifMakeMapObject(256, nullptr);
        if (!map) throw Error(path + ": out of memory for the colour map");
        for (int i = 0; i < 256; ++i) {
            const Rgb& c = palette[std::size_t(std::min<std::size_t>(std::size_t(i), palette.size() - 1))];
            map->Colors[i] = GifColorType{c[0], c[1], c[2]};
        }
        const int screen = EGifPutScreenDesc(file.gif, width, height, 8, 0, map);
        GifFreeMapObject(map);  // the writer keeps its own copy
        check(screen, "writing the screen descriptor");

        // Loop forever: the NETSCAPE2.0 application block, sub-block {1, loop count 0 (little-endian)}.
        static const GifByteType netscape[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
        static const GifByteType loop_forever[] = {1, 0, 0};
        check(EGifPutExtensionLeader(file.gif, APPLICATION_EXT_FUNC_CODE), "writing the loop extension");
        check(EGifPutExtensionBlock(file.gif, sizeof netscape, netscape), "writing the loop extension");
        check(EGifPutExtensionBlock(file.gif, sizeof loop_forever, loop_forever), "writing the loop extension");
        check(EGifPutExtensionTrailer(file.gif), "writing the loop extension");

        GraphicsControlBlock gcb;
        gcb.DisposalMode = DISPOSE_DO_NOT;
        gcb.UserInputFlag = false;
        gcb.DelayTime = delay_cs;
        gcb.TransparentColor = NO_TRANSPARENT_COLOR;
        GifByteType gce[4];
        const std::size_t gce_size = EGifGCBToExtension(&gcb, gce);

        std::vector<std::uint8_t> indices;
        for (int k = 0; k < frame_count; ++k) {
            indices.assign(std::size_t(width) * std::size_t(height), 0);
            frame(k, indices);
            if (indices.size() != std::size_t(width) * std::size_t(height))
                throw Error(path + ": frame " + std::to_string(k) + " has " + std::to_string(indices.size()) +
                            " pixels, the GIF " + std::to_string(width * height));
            check(EGifPutExtension(file.gif, GRAPHICS_EXT_FUNC_CODE, int(gce_size), gce), "writing a frame delay");
            check(EGifPutImageDesc(file.gif, 0, 0, width, height, false, nullptr), "writing a frame");
            for (int y = 0; y < height; ++y)
                check(EGifPutLine(file.gif, indices.data() + std::size_t(y) * std::size_t(width), width), "writing a frame");
        }
        GifFileType* gif = file.gif;
        file.gif = nullptr;
        if (EGifCloseFile(gif, &error) != GIF_OK) {
            const char* message = GifErrorString(error);
            throw Error(path + ": closing the GIF failed: " + (message ? message : std::to_string(error)));
        }
    });
}

}  // namespace loopfield::cli
