#include "loopfield/io/exr.hpp"

#include <cmath>
#include <limits>
#include <ostream>
#include <vector>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfVecAttribute.h>

#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"
#include "exr_check.hpp"
#include "io_util.hpp"
#include "loopfield/io/frame_files.hpp"

namespace loopfield::io {
using detail::fail;
namespace {

constexpr const char* kDims = "loopfield.dims";
constexpr const char* kOrigin = "loopfield.origin";
constexpr const char* kVoxelSize = "loopfield.voxelSize";
constexpr const char* kTilesX = "loopfield.tilesX";
constexpr const char* kFps = "loopfield.fps";
constexpr const char* kLoopLength = "loopfield.loopLength";
constexpr const char* kLoopFrame = "loopfield.loopFrame";
constexpr const char* kChannels[3] = {"R", "G", "B"};

// OpenEXR writes through its own stream type; this one forwards to the atomic writer's stream.
class OStreamAdapter final : public Imf::OStream {
public:
    OStreamAdapter(std::ostream& out, const std::string& path) : Imf::OStream(path.c_str()), out_(out) {}
    void write(const char c[], int n) override {
        out_.write(c, n);
        if (!out_) throw Error(std::string(fileName()) + ": write failed");
    }
    uint64_t tellp() override { return uint64_t(out_.tellp()); }
    void seekp(uint64_t pos) override { out_.seekp(std::streamoff(pos)); }

private:
    std::ostream& out_;
};

Imf::Compression to_imf(ExrCompression c) {
    switch (c) {
        case ExrCompression::none: return Imf::NO_COMPRESSION;
        case ExrCompression::rle: return Imf::RLE_COMPRESSION;
        case ExrCompression::zips: return Imf::ZIPS_COMPRESSION;
        case ExrCompression::zip: return Imf::ZIP_COMPRESSION;
        case ExrCompression::piz: return Imf::PIZ_COMPRESSION;
    }
    throw Error("unknown EXR compression");
}

// Width and height in 64 bits: a header's claimed dims times the tiles can pass int before it is checked.
struct AtlasShape {
    int tiles_x = 0, tiles_y = 0;
    std::int64_t width = 0, height = 0;
};

AtlasShape atlas_shape(const glm::ivec3& dims, int tiles_x) {
    AtlasShape s;
    s.tiles_x = tiles_x;
    s.tiles_y = int((std::int64_t(dims.z) + tiles_x - 1) / tiles_x);  // tiles_x in [1, dims.z]: fits
    s.width = std::int64_t(dims.x) * tiles_x;
    s.height = std::int64_t(dims.y) * s.tiles_y;
    return s;
}

// Atlas pixel (row-major, top-left first) of voxel (x, y, z).
std::size_t atlas_pixel(const AtlasShape& s, const glm::ivec3& dims, int x, int y, int z) {
    const std::size_t px = std::size_t(z % s.tiles_x) * std::size_t(dims.x) + std::size_t(x);
    const std::size_t py = std::size_t(z / s.tiles_x) * std::size_t(dims.y) + std::size_t(y);
    return py * std::size_t(s.width) + px;
}

template <class T>
const T* find_attribute(const Imf::Header& h, const char* name, const std::string& path) {
    const auto it = h.find(name);
    if (it == h.end()) return nullptr;
    const T* typed = dynamic_cast<const T*>(&it.attribute());
    if (!typed) fail(path, std::string("attribute ") + name + " has type " + it.attribute().typeName());
    return typed;
}

// Converts an OpenEXR exception into our Error naming the file.
template <class F>
auto exr_call(const std::string& path, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        fail(path, std::string("OpenEXR: ") + e.what());
    }
}

template <class Pixel>
void write_atlas(Imf::OStream& stream, Imf::Header& header, Imf::PixelType type, const AtlasShape& s,
                 const Grid& grid, const Frame& frame) {
    std::vector<Pixel> atlas(std::size_t(s.width) * std::size_t(s.height) * 3, Pixel(0.0f));
    const glm::ivec3 d = grid.dims;
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y) {
            const glm::vec3* row = frame.data() + grid.index(0, y, z);
            Pixel* out = atlas.data() + atlas_pixel(s, d, 0, y, z) * 3;
            for (int x = 0; x < d.x; ++x)
                for (int c = 0; c < 3; ++c) out[3 * x + c] = Pixel(row[x][c]);
        }
    for (const char* name : kChannels) header.channels().insert(name, Imf::Channel(type));
    Imf::OutputFile file(stream, header);
    Imf::FrameBuffer fb;
    const std::size_t xs = 3 * sizeof(Pixel), ys = xs * std::size_t(s.width);
    for (int c = 0; c < 3; ++c)
        fb.insert(kChannels[c], Imf::Slice(type, reinterpret_cast<char*>(atlas.data() + c), xs, ys));
    file.setFrameBuffer(fb);
    file.writePixels(int(s.height));
}

}  // namespace

int default_tiles_x(int slices) {
    if (slices < 1) throw Error("EXR atlas: slice count " + std::to_string(slices) + " is not positive");
    int t = int(std::ceil(std::sqrt(double(slices))));
    while (t > 1 && (t - 1) * (t - 1) >= slices) --t;  // guard against sqrt rounding up
    return t;
}

void write_exr_frame(const std::string& path, const Grid& grid, const Frame& frame, const ExrFrameMeta& meta,
                     const ExrWriteOptions& options) {
    try {
        grid.validate();
    } catch (const Error& e) {
        fail(path, e.what());
    }
    validate_frame(grid, frame, path);
    if (!(std::isfinite(meta.fps) && meta.fps > 0)) fail(path, "frame rate " + std::to_string(meta.fps) + " is not positive");
    if (meta.loop_length < 0 || (meta.loop_length > 0 && (meta.loop_frame < 0 || meta.loop_frame >= meta.loop_length)))
        fail(path, "loop frame " + std::to_string(meta.loop_frame) + " is outside the loop of " +
                       std::to_string(meta.loop_length) + " frames");
    const int tiles_x = options.tiles_x == 0 ? default_tiles_x(grid.dims.z) : options.tiles_x;
    if (tiles_x < 1 || tiles_x > grid.dims.z)
        fail(path, "tiles per row " + std::to_string(tiles_x) + " must be in [1, " + std::to_string(grid.dims.z) + "]");
    const AtlasShape s = atlas_shape(grid.dims, tiles_x);
    if (double(s.width) * double(s.height) > double(std::numeric_limits<int>::max()))
        fail(path, "atlas of " + std::to_string(s.width) + " x " + std::to_string(s.height) + " pixels is too large");
    if (options.pixel_type == ExrPixelType::half) {
        const float max_half = 65504.0f;
        for (std::size_t i = 0; i < frame.size(); ++i)
            for (int c = 0; c < 3; ++c)
                if (std::fabs(frame[i][c]) > max_half)
                    fail(path, "velocity component " + std::to_string(frame[i][c]) + " at voxel " + std::to_string(i) +
                                   " exceeds the half-float range (65504); write float pixels");
    }

    Imf::Header header(int(s.width), int(s.height));
    header.compression() = to_imf(options.compression);
    header.insert(kDims, Imf::V3iAttribute(Imath::V3i(grid.dims.x, grid.dims.y, grid.dims.z)));
    header.insert(kOrigin, Imf::V3dAttribute(Imath::V3d(grid.origin.x, grid.origin.y, grid.origin.z)));
    header.insert(kVoxelSize, Imf::DoubleAttribute(grid.voxel_size));
    header.insert(kTilesX, Imf::IntAttribute(tiles_x));
    header.insert(kFps, Imf::DoubleAttribute(meta.fps));
    if (meta.loop_length > 0) {
        header.insert(kLoopLength, Imf::IntAttribute(meta.loop_length));
        header.insert(kLoopFrame, Imf::IntAttribute(meta.loop_frame));
    }
    write_file_atomically(path, [&](std::ostream& out) {
        exr_call(path, [&] {
            OStreamAdapter stream(out, path);
            if (options.pixel_type == ExrPixelType::half)
                write_atlas<half>(stream, header, Imf::HALF, s, grid, frame);
            else
                write_atlas<float>(stream, header, Imf::FLOAT, s, grid, frame);
        });
    });
}

namespace {

// Opens a file and checks it is a single scanline part (the one we read), once its header has been
// checked: OpenEXR allocates what a damaged header claims before it reads it.
struct OpenedExr {
    explicit OpenedExr(const std::string& path) : file((detail::check_exr_file(path), path.c_str())), part(file, 0) {
        if (file.parts() != 1) fail(path, "has " + std::to_string(file.parts()) + " parts; a frame is one scanline part");
    }
    Imf::MultiPartInputFile file;
    Imf::InputPart part;
};

ExrFrameInfo info_from_header(const std::string& path, const Imf::Header& h, const ExrReadOptions& options) {
    {
        if (h.hasTileDescription()) fail(path, "is a tiled EXR; a frame atlas is one scanline image");
        ExrFrameInfo info;
        std::string present;
        for (auto it = h.channels().begin(); it != h.channels().end(); ++it)
            present += std::string(present.empty() ? "" : ", ") + it.name();
        for (int c = 0; c < 3; ++c) {
            const Imf::Channel* ch = h.channels().findChannel(kChannels[c]);
            if (!ch)
                fail(path, std::string("has no channel ") + kChannels[c] + " (R, G, B = vx, vy, vz are needed; found " +
                               (present.empty() ? "none" : present) + ")");
            if (ch->type != Imf::HALF && ch->type != Imf::FLOAT)
                fail(path, std::string("channel ") + kChannels[c] + " is 32-bit unsigned int; half or float is needed");
            if (ch->xSampling != 1 || ch->ySampling != 1)
                fail(path, std::string("channel ") + kChannels[c] + " is subsampled");
            if (c == 0) info.pixel_type = ch->type == Imf::HALF ? ExrPixelType::half : ExrPixelType::float32;
        }
        const Imath::Box2i dw = h.dataWindow();
        const int width = dw.max.x - dw.min.x + 1, height = dw.max.y - dw.min.y + 1;

        const auto* dims = find_attribute<Imf::V3iAttribute>(h, kDims, path);
        info.has_loopfield_attributes = dims != nullptr;
        if (dims) {
            const Imath::V3i d = dims->value();
            info.grid.dims = {d.x, d.y, d.z};
            const auto* tiles = find_attribute<Imf::IntAttribute>(h, kTilesX, path);
            if (!tiles) fail(path, std::string("has ") + kDims + " but no " + kTilesX);
            info.tiles_x = tiles->value();
            if (options.tiles_x && options.tiles_x != info.tiles_x)
                fail(path, "header says " + std::to_string(info.tiles_x) + " tiles per row, but " +
                               std::to_string(options.tiles_x) + " were stated");
            if (options.slices && options.slices != d.z)
                fail(path, "header says " + std::to_string(d.z) + " slices, but " + std::to_string(options.slices) +
                               " were stated");
            info.grid.origin = options.placement.origin;
            info.grid.voxel_size = options.placement.voxel_size;
            if (const auto* o = find_attribute<Imf::V3dAttribute>(h, kOrigin, path))
                info.grid.origin = {o->value().x, o->value().y, o->value().z};
            if (const auto* v = find_attribute<Imf::DoubleAttribute>(h, kVoxelSize, path)) info.grid.voxel_size = v->value();
            info.meta.fps = options.fps;
            if (const auto* f = find_attribute<Imf::DoubleAttribute>(h, kFps, path)) info.meta.fps = f->value();
            if (const auto* k = find_attribute<Imf::IntAttribute>(h, kLoopLength, path)) info.meta.loop_length = k->value();
            if (const auto* k = find_attribute<Imf::IntAttribute>(h, kLoopFrame, path)) info.meta.loop_frame = k->value();
        } else {
            if (!options.tiles_x || !options.slices)
                fail(path, "is a plain atlas without loopfield attributes; state the tiles per row and the slice count "
                           "(--tiles-x, --slices)");
            info.tiles_x = options.tiles_x;
            const int tiles_y = (options.slices + options.tiles_x - 1) / options.tiles_x;
            if (options.tiles_x < 1 || options.slices < 1 || width % options.tiles_x != 0 || height % tiles_y != 0)
                fail(path, "atlas of " + std::to_string(width) + " x " + std::to_string(height) +
                               " pixels does not divide into " + std::to_string(options.tiles_x) + " x " +
                               std::to_string(tiles_y) + " tiles (" + std::to_string(options.slices) + " slices, " +
                               std::to_string(options.tiles_x) + " per row)");
            info.grid = options.placement;
            info.grid.dims = {width / options.tiles_x, height / tiles_y, options.slices};
            info.meta.fps = options.fps;
        }
        try {
            info.grid.validate();
        } catch (const Error& e) {
            fail(path, e.what());
        }
        if (info.tiles_x < 1 || info.tiles_x > info.grid.dims.z)
            fail(path, "tiles per row " + std::to_string(info.tiles_x) + " is outside [1, " +
                           std::to_string(info.grid.dims.z) + "]");
        const AtlasShape s = atlas_shape(info.grid.dims, info.tiles_x);
        if (s.width != width || s.height != height)
            fail(path, "atlas is " + std::to_string(width) + " x " + std::to_string(height) + " pixels, but " +
                           describe(info.grid) + " in " + std::to_string(info.tiles_x) + " tiles per row needs " +
                           std::to_string(s.width) + " x " + std::to_string(s.height));
        return info;
    }
}

}  // namespace

ExrFrameInfo read_exr_info(const std::string& path, const ExrReadOptions& options) {
    return exr_call(path, [&] {
        OpenedExr exr(path);
        return info_from_header(path, exr.part.header(), options);
    });
}

Frame read_exr_frame(const std::string& path, const ExrReadOptions& options, ExrFrameInfo* info_out) {
    ExrFrameInfo info;
    std::vector<float> atlas;
    exr_call(path, [&] {
        OpenedExr exr(path);
        Imf::InputPart& file = exr.part;
        info = info_from_header(path, file.header(), options);
        const AtlasShape s = atlas_shape(info.grid.dims, info.tiles_x);
        atlas.resize(std::size_t(s.width) * std::size_t(s.height) * 3);
        const Imath::Box2i dw = file.header().dataWindow();
        const std::size_t xs = 3 * sizeof(float), ys = xs * std::size_t(s.width);
        // OpenEXR addresses the buffer by absolute pixel coordinates: Slice::Make shifts the base to the
        // data window in integer arithmetic (a pointer moved outside the buffer would be undefined).
        Imf::FrameBuffer fb;
        for (int c = 0; c < 3; ++c)
            fb.insert(kChannels[c], Imf::Slice::Make(Imf::FLOAT, atlas.data() + c, dw.min, s.width, s.height, xs, ys));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
    });
    const glm::ivec3 d = info.grid.dims;
    const AtlasShape s = atlas_shape(d, info.tiles_x);
    Frame frame(info.grid.voxel_count());
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y) {
            const float* in = atlas.data() + atlas_pixel(s, d, 0, y, z) * 3;
            glm::vec3* row = frame.data() + info.grid.index(0, y, z);
            for (int x = 0; x < d.x; ++x) row[x] = {in[3 * x], in[3 * x + 1], in[3 * x + 2]};
        }
    validate_frame(info.grid, frame, path);
    if (info_out) *info_out = info;
    return frame;
}

std::unique_ptr<FileFrameSource> open_exr_sequence(const std::string& input, const ExrReadOptions& options) {
    std::vector<FrameFile> files = find_frame_files(input, "exr");
    const ExrFrameInfo first = read_exr_info(files.front().path, options);
    for (std::size_t i = 1; i < files.size(); ++i) {
        const ExrFrameInfo info = read_exr_info(files[i].path, options);
        if (info.grid != first.grid)
            fail(files[i].path, "grid " + describe(info.grid) + " differs from " + describe(first.grid) + " of " +
                                    files[0].path);
    }
    auto read = [options](const std::string& path, Grid& grid) {
        ExrFrameInfo info;
        Frame frame = read_exr_frame(path, options, &info);
        grid = info.grid;
        return frame;
    };
    return std::make_unique<FileFrameSource>(std::move(files), first.grid, first.meta.fps, read);
}

Sequence read_exr_sequence(const std::string& input, const ExrReadOptions& options) {
    return read_all(*open_exr_sequence(input, options));
}

}  // namespace loopfield::io
