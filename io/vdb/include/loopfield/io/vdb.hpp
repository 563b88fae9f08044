// loopfield — OpenVDB velocity caches (Houdini, Blender/Mantaflow, EmberGen) in, looped frames out.
//
// Reading turns a sequence of sparse .vdb files, one per frame, into dense
// frames on one Grid (DESIGN.md "Conventions"); writing stores one dense frame
// as a sparse, cell-centred vector grid that Houdini and Blender import.
// OpenVDB itself stays inside this library's .cpp files: this header is plain C++.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/channels.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::io {

/// A box of voxels in a file's index space, both corners inclusive (as
/// OpenVDB's CoordBBox). Empty when any max < min.
struct VoxelBox {
    glm::ivec3 min{0, 0, 0};
    glm::ivec3 max{-1, -1, -1};

    bool empty() const { return max.x < min.x || max.y < min.y || max.z < min.z; }
    /// Voxels along each axis, in 64-bit arithmetic saturated at INT_MAX (corners far apart must
    /// not overflow; a reader refuses such a size).
    glm::ivec3 dims() const {
        if (empty()) return glm::ivec3(0);
        glm::ivec3 d;
        for (int a = 0; a < 3; ++a) d[a] = int(std::min<std::int64_t>(std::int64_t(max[a]) - min[a] + 1, INT32_MAX));
        return d;
    }
    bool contains(const VoxelBox& other) const;
    /// Smallest box holding both (an empty box adds nothing).
    VoxelBox united(const VoxelBox& other) const;
    /// "[1, 1, 7] -> [44, 15, 59] (44 x 15 x 53)".
    std::string describe() const;
};

/// How the dense domain of a sparse sequence is chosen.
enum class VdbDomainRule {
    /// The user's box if given, else the writer's `file_base_resolution`
    /// (Blender) when every frame has it, else the union of active boxes.
    automatic,
    /// Union over the sequence of the velocity grid's active voxel boxes.
    active_union,
    /// Index box [0, file_base_resolution - 1]; an error if a frame lacks it.
    base_resolution,
    /// VdbReadOptions::box.
    user_box,
};

/// "automatic", "active", "resolution", "box".
const char* to_string(VdbDomainRule rule);

/// What the velocity grid's values are measured in.
enum class VdbVelocityUnit {
    /// Mantaflow's when the velocity grid carries Blender's `file_voxel_size` metadata (Blender's
    /// fluid cache writes it; no other writer here does), else world units per second.
    automatic,
    /// World units per second: read as stored (Houdini, EmberGen, loopfield's own files).
    world_per_second,
    /// Mantaflow's: grid cells per Mantaflow time unit, a frame being 0.1 * 25 / fps * time scale of
    /// those units, so world units per second of playback = value * 2.5 * voxel size * time scale.
    mantaflow,
};

/// "auto", "world", "mantaflow".
const char* to_string(VdbVelocityUnit unit);
/// Throws Error naming the text and the known words.
VdbVelocityUnit parse_vdb_velocity_unit(const std::string& text);

struct VdbReadOptions {
    /// Velocity grid name; empty: the first of "vel", "velocity", "v" in the file.
    std::string grid;
    /// Fill missing frame numbers by linear interpolation of the nearest frames
    /// on each side (reported); when false a gap is an error naming the frame.
    bool fill_gaps = false;
    VdbDomainRule domain = VdbDomainRule::automatic;
    /// The domain when `domain` is user_box (index space, inclusive).
    VoxelBox box;
    /// > 0: the sequence's frame rate. 0: the files' `frame_rate` metadata
    /// (written by write_vdb_frame), else 24.
    double fps = 0.0;
    /// The velocity's unit; a Mantaflow velocity is converted to world units per second.
    VdbVelocityUnit velocity_unit = VdbVelocityUnit::automatic;
    /// The Blender fluid domain's Time Scale, which the cache does not record (Mantaflow units only).
    double mantaflow_time_scale = 1.0;
};

/// Sets options.domain (and options.box) from the text a user types: "auto",
/// "active", "resolution", or a box "i0,j0,k0,i1,j1,k1" (inclusive index
/// corners, as OpenVDB prints bounding boxes). Throws Error naming the text.
void parse_vdb_domain(const std::string& text, VdbReadOptions& options);

/// What the reader chose and found, for the terminal (describe()) and for tests.
struct VdbReadReport {
    std::vector<std::string> files;        ///< files read, in frame order
    std::vector<long long> frame_numbers;  ///< number of every output frame, filled ones included
    std::vector<long long> filled_frames;  ///< numbers made by interpolation (fill_gaps)
    std::string grid_name;                 ///< the velocity grid used
    std::string grid_class;                ///< OpenVDB's name: "staggered", "fog volume", "unknown", ...
    bool staggered = false;                ///< face values converted to voxel centres
    bool half_float = false;               ///< stored as 16-bit floats in the file
    VdbDomainRule domain_rule = VdbDomainRule::automatic;  ///< the rule actually applied
    VoxelBox domain;                       ///< the dense domain in the files' index space
    std::string domain_reason;             ///< why this domain, in words
    std::string fps_source;                ///< "option", "file metadata frame_rate", "default"
    VdbVelocityUnit velocity_unit = VdbVelocityUnit::world_per_second;  ///< the unit applied (never automatic)
    std::string velocity_unit_reason;      ///< why that unit, in words
    double velocity_scale = 1.0;           ///< what the stored values were multiplied by

    /// Several lines: files and frames, grid, domain (with the reason), frame rate, velocity unit, gaps filled.
    std::string describe() const;
};

struct VdbSequence {
    Sequence sequence;
    VdbReadReport report;
};

/// Reads a velocity cache. `input` is one .vdb file, a directory of .vdb files
/// (sorted by the frame number in their names; one naming pattern only), or a
/// pattern with one printf field (`fluid_data_%04d.vdb`, `%d`) or one run of
/// `#` (`fluid_data_####.vdb`, zero-padded to the run's length); see
/// find_frame_files in loopfield/io/frame_files.hpp.
/// The grid's transform must be a uniform, unrotated scale plus translation,
/// the same in every file. Inactive voxels take the grid's background value.
/// Throws Error naming the file and problem: no files, no velocity grid (the
/// message lists the file's grids and their types), a scalar grid, a refused
/// transform, a gap without fill_gaps, a non-finite value.
VdbSequence read_vdb_sequence(const std::string& input, const VdbReadOptions& options = {});

/// The same reading frame by frame, for the bake (which asks only for the
/// frames it needs, so a long cache never sits in memory whole). The
/// constructor reads only the files' metadata and chooses the domain, so
/// grid(), frame_count() and report() are known at once; load(i) reads one
/// file (a filled gap interpolates its two neighbours; the last two files
/// read are kept). Not thread-safe: one thread at a time, as FrameSource says.
class VdbFrameSource final : public FrameSource {
public:
    explicit VdbFrameSource(const std::string& input, const VdbReadOptions& options = {});
    ~VdbFrameSource() override;
    VdbFrameSource(const VdbFrameSource&) = delete;
    VdbFrameSource& operator=(const VdbFrameSource&) = delete;

    const Grid& grid() const override;
    double fps() const override;
    int frame_count() const override;
    /// Frame `index` in [0, frame_count()); throws Error naming the file on a bad read.
    std::shared_ptr<const Frame> load(int index) override;
    const VdbReadReport& report() const;
    /// A float grid of the same cache (density, temperature, flame), frame for frame with this
    /// source on its domain and filled gaps: a scalar channel for the bake (loopfield/channels.hpp).
    /// Inactive voxels take the grid's background. Throws Error naming the file now when the first
    /// file has no float grid of that name (listing its grids), and from load() for a later file that
    /// lacks it or places it otherwise than the velocity. Independent of this source's own loads.
    std::unique_ptr<ScalarSource> scalar_channel(const std::string& name) const;

private:
    struct Plan;
    struct Recent;
    class ScalarChannel;
    std::shared_ptr<Plan> plan_;
    std::unique_ptr<Recent> recent_;
    friend VdbSequence read_vdb_sequence(const std::string&, const VdbReadOptions&);  // reads files in parallel
};

/// Makes io::open_input() (loopfield/io/input.hpp) read .vdb caches, format "vdb", frame by frame
/// through a VdbFrameSource with the VDB fields of io::InputOptions; its report is the reader's
/// describe(). Calling it again changes nothing.
void add_vdb_input();

struct VdbGridInfo {
    std::string name;
    std::string value_type;          ///< "vec3s", "float", ...
    std::string grid_class;          ///< "staggered", "fog volume", ...
    std::int64_t active_voxels = 0;  ///< voxels (tiles counted voxel by voxel) that hold a value
    VoxelBox active;                 ///< the box of the active voxels; empty when there are none
};
/// The grids in one .vdb file, in file order. Reads the metadata only, when the writer recorded
/// the active voxels there (OpenVDB's file_voxel_count, file_bbox_min/max); else the grid's voxels.
std::vector<VdbGridInfo> list_vdb_grids(const std::string& path);

/// A scalar channel to write beside the velocity: its grid name and one frame on the same grid.
struct VdbScalarGrid {
    std::string name;
    const ScalarFrame* frame = nullptr;
};

struct VdbWriteOptions {
    std::string grid_name = "vel";
    /// Voxels with |v| <= tolerance are left inactive (background 0); the rest
    /// are stored exactly. 0 keeps every non-zero voxel.
    float tolerance = 0.0f;
    /// Store 16-bit floats (Blender's choice: half the size, ~3 decimal digits).
    bool half_float = false;
    /// Written as grid metadata: frame_rate (double), loop_length (int32,
    /// omitted when 0), frame_index (int32), so the loop survives a round trip
    /// through Houdini or Blender.
    double fps = 24.0;
    int loop_length = 0;
    int frame_index = 0;
};

/// Writes one dense frame as a sparse Vec3f grid, cell-centred (grid class
/// unknown, vector type contravariant-relative as Houdini's vel), whose
/// transform puts voxel (i, j, k)'s centre at grid.voxel_center(i, j, k).
/// The domain is recorded as `file_base_resolution`, so read_vdb_sequence
/// restores the full grid however sparse the frame is. Blosc-compressed,
/// written to a temporary file beside `path` and renamed.
/// `scalars`, if any, are written beside it as float fog volumes on the same voxels (voxels equal to
/// 0 inactive) carrying the same metadata, so Blender renders the loop as smoke and fire; names must
/// differ from each other and from the velocity's.
void write_vdb_frame(const std::string& path, const Grid& grid, const Frame& frame,
                     const VdbWriteOptions& options = {}, const std::vector<VdbScalarGrid>& scalars = {});

/// A looped VDB sequence written frame by frame into a directory, all or nothing: frames go to a
/// staging directory beside it, and commit() moves them in, then removes an earlier loop's files of
/// the same stem past the new ones (so no frame of a longer old loop is left behind). Destroyed
/// without commit() (a cancelled or failed bake), it removes the staging directory and the parent
/// directories it made, and leaves the directory as it was.
class VdbSequenceWriter {
public:
    /// Files `directory/stem.0000.vdb` ... for frames 0 .. K-1 of `grid`. Throws Error naming the
    /// directory when it is a file, or when its parent or the staging directory cannot be made.
    VdbSequenceWriter(std::string directory, const Grid& grid, const VdbWriteOptions& options,
                      std::string stem = "loop");
    ~VdbSequenceWriter();
    VdbSequenceWriter(const VdbSequenceWriter&) = delete;
    VdbSequenceWriter& operator=(const VdbSequenceWriter&) = delete;

    /// Frame t with its scalar channels (names as given at write, frames as the bake's sink gives them).
    void add(int t, const Frame& velocity, const std::vector<std::string>& names,
             const std::vector<const ScalarFrame*>& scalars);
    /// Moves the frames written into the directory; returns their paths in frame order.
    std::vector<std::string> commit();

private:
    std::string directory_, staging_, stem_;
    std::vector<std::string> made_parents_;  // parent directories this writer made, innermost first
    Grid grid_;
    VdbWriteOptions options_;
    std::vector<std::string> names_;  // file names written, in frame order
    bool committed_ = false;
};

}  // namespace loopfield::io
