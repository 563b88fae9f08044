// loopfield — OpenEXR volume frames as slice atlases (DESIGN.md "Formats at the edges").
//
// EXR has no 3D type, so a frame of nx × ny × nz voxels is one scanline image
// of (nx · tiles_x) × (ny · tiles_y) pixels, tiles_y = ceil(nz / tiles_x).
// Slice z is the tile at column z mod tiles_x, row z div tiles_x, counted
// row-major from the top-left; inside a tile, voxel (x, y) is pixel column x,
// pixel row y (row 0 at the top). Channels R, G, B hold vx, vy, vz as half or
// float. Tiles past the last slice are zero. The grid and timing live in
// header attributes:
//
//   loopfield.dims       v3i     nx, ny, nz
//   loopfield.origin     v3d     world position of the grid's corner
//   loopfield.voxelSize  double  h
//   loopfield.tilesX     int     tiles per atlas row
//   loopfield.fps        double  frame rate
//   loopfield.loopLength int     K, when the frame belongs to a baked loop
//   loopfield.loopFrame  int     this frame's index in [0, K)
//
// This is the tiled layout engines import as volume textures. A plain atlas
// without these attributes is read when the caller states tiles_x and the
// slice count.
#pragma once

#include <string>

#include <memory>

#include "loopfield/grid.hpp"
#include "loopfield/io/file_source.hpp"

namespace loopfield::io {

enum class ExrPixelType { half, float32 };
/// Lossless codecs only: a velocity written and read back is unchanged (up to the pixel type).
enum class ExrCompression { none, rle, zips, zip, piz };

struct ExrWriteOptions {
    ExrPixelType pixel_type = ExrPixelType::float32;
    // none: float velocities barely compress (zip saves ~3 % at ~15x the write time, see
    // bench/io); half + zip halves the file again. Any lossless codec reads back the same.
    ExrCompression compression = ExrCompression::none;
    int tiles_x = 0;  // tiles per atlas row; 0 = ceil(sqrt(nz)), a near-square atlas
};

/// Timing carried with a frame.
struct ExrFrameMeta {
    double fps = 24.0;
    int loop_length = 0;  // K; 0 = not part of a baked loop
    int loop_frame = -1;  // index in [0, K) when loop_length > 0
};

/// How to read an atlas. Files that carry our attributes need nothing; for a
/// plain atlas, tiles_x and slices (nz) are required and the grid's origin and
/// voxel size come from `placement`, the frame rate from `fps`.
struct ExrReadOptions {
    int tiles_x = 0;  // 0 = not stated
    int slices = 0;   // 0 = not stated
    Grid placement;
    double fps = 24.0;
};

/// What a file's header says, without its pixels.
struct ExrFrameInfo {
    Grid grid;
    int tiles_x = 0;
    ExrFrameMeta meta;
    ExrPixelType pixel_type = ExrPixelType::float32;  // of the R channel
    bool has_loopfield_attributes = false;
};

/// The atlas's tile count per row when the caller does not choose one.
int default_tiles_x(int slices);

/// Writes one frame; validates the grid, the frame (size, NaN, Inf) and, for
/// half pixels, that every component fits half's range. Written to a temporary
/// file beside `path` and renamed. Throws Error naming the file.
void write_exr_frame(const std::string& path, const Grid& grid, const Frame& frame, const ExrFrameMeta& meta,
                     const ExrWriteOptions& options = {});

/// Reads a header. Throws Error naming the file: not an EXR, more than one
/// part, a missing R, G or B channel (listing those present), a channel that is
/// not half or float, an atlas whose size does not divide into the tiles, or
/// attributes that contradict the stated tiles / slices.
ExrFrameInfo read_exr_info(const std::string& path, const ExrReadOptions& options = {});

/// Reads one frame (any pixel type is returned as float32); `info`, if given, receives the header.
Frame read_exr_frame(const std::string& path, const ExrReadOptions& options = {}, ExrFrameInfo* info = nullptr);

/// Reads a sequence: `input` is one file, a pattern (frame.%04d.exr,
/// frame.####.exr) or a directory of .exr files ordered by frame number (see
/// find_frame_files). Every frame must have the first frame's grid; a gap in
/// the numbering, or a frame with another grid, is an error naming the file.
Sequence read_exr_sequence(const std::string& input, const ExrReadOptions& options = {});

/// The same sequence loaded on demand (for the bake's bounded memory): every
/// header is read and checked up front, each frame's pixels when it is loaded.
std::unique_ptr<FileFrameSource> open_exr_sequence(const std::string& input, const ExrReadOptions& options = {});

}  // namespace loopfield::io
