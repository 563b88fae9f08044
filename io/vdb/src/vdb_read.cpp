// Reading OpenVDB velocity caches into dense frames. One of the two files that include OpenVDB.
#include "loopfield/io/vdb.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <openvdb/openvdb.h>
#include <tbb/parallel_for.h>

#include "loopfield/channels.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/frame_files.hpp"
#include "vdb_check.hpp"

namespace loopfield::io {

namespace {

// ---- OpenVDB access ----

std::string vdb_error(const std::string& path, const std::exception& e) {
    return path + ": OpenVDB could not read the file (" + e.what() + ")";
}

// Opens a file for whole-grid reads (no delayed loading: every voxel is needed at once), once its
// structure has been checked: OpenVDB allocates what a damaged file claims before it reads it.
std::unique_ptr<openvdb::io::File> open_vdb(const std::string& path) {
    detail::check_vdb_file(path);
    openvdb::initialize();
    auto file = std::make_unique<openvdb::io::File>(path);
    try {
        file->open(/*delayLoad=*/false);
    } catch (const std::exception& e) {
        throw Error(vdb_error(path, e));
    }
    return file;
}

std::string class_name(const openvdb::GridBase& grid) {
    return openvdb::GridBase::gridClassToString(grid.getGridClass());
}

std::string list_grids(const openvdb::GridPtrVec& grids) {
    std::string list;
    for (const auto& g : grids)
        list += (list.empty() ? "" : ", ") + g->getName() + " (" + g->valueType() + ", " + class_name(*g) + ")";
    return list.empty() ? "none" : list;
}

// The velocity grid's metadata (and transform; no voxels) in one file, by the naming rule.
openvdb::GridBase::Ptr pick_grid(const std::string& path, const openvdb::GridPtrVec& grids,
                                 const std::string& wanted) {
    auto named = [&grids](const std::string& name) -> openvdb::GridBase::Ptr {
        for (const auto& g : grids)
            if (g->getName() == name) return g;
        return nullptr;
    };
    openvdb::GridBase::Ptr grid;
    if (!wanted.empty()) {
        grid = named(wanted);
        if (!grid) throw Error(path + ": no grid named '" + wanted + "'; the file has " + list_grids(grids));
    } else {
        for (const char* name : {"vel", "velocity", "v"})
            if ((grid = named(name))) break;
        if (!grid) {
            // Houdini volumes converted one component at a time give vel.x, vel.y, vel.z scalar grids.
            std::string split;
            for (const char* name : {"vel", "velocity", "v"})
                if (split.empty() && named(std::string(name) + ".x") && named(std::string(name) + ".y") &&
                    named(std::string(name) + ".z"))
                    split = std::string("; the velocity is split into scalar grids ") + name + ".x, " + name + ".y, " +
                            name + ".z: merge them into one vector grid (Houdini: VDB Vector Merge) first";
            throw Error(path + ": no velocity grid (looked for vel, velocity, v); the file has " + list_grids(grids) +
                        (split.empty() ? "; name one with --grid" : split));
        }
    }
    if (grid->valueType() != "vec3s" && grid->valueType() != "vec3d")
        throw Error(path + ": grid '" + grid->getName() + "' holds " + grid->valueType() +
                    " values, not 3-vectors (vec3s or vec3d); the file has " + list_grids(grids));
    return grid;
}

// Voxel size and translation of an unrotated, uniform index-to-world map; refuses anything else.
struct Placement {
    double voxel_size = 1.0;
    glm::dvec3 translation{0.0};
};

Placement placement_of(const std::string& path, const openvdb::GridBase& grid) {
    const openvdb::math::Transform& xf = grid.transform();
    std::ostringstream matrix;
    if (!xf.isLinear())
        throw Error(path + ": grid '" + grid.getName() + "' has a non-linear (" + xf.mapType() +
                    ") transform; only a uniform scale and translation can be read");
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    matrix << m;
    const double h = m(0, 0);
    const double eps = 1e-6 * std::abs(h);
    bool axis_aligned = true;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (r != c && std::abs(m(r, c)) > eps) axis_aligned = false;
    if (!axis_aligned)
        throw Error(path + ": grid '" + grid.getName() + "' is rotated or sheared (index-to-world " + matrix.str() +
                    "); only an axis-aligned grid can be read");
    if (!(h > 0.0) || std::abs(m(1, 1) - h) > eps || std::abs(m(2, 2) - h) > eps)
        throw Error(path + ": grid '" + grid.getName() + "' has voxel size (" + std::to_string(m(0, 0)) + ", " +
                    std::to_string(m(1, 1)) + ", " + std::to_string(m(2, 2)) +
                    "); only a uniform, positive scale can be read");
    const openvdb::Vec3d t = m.getTranslation();
    return {h, {t.x(), t.y(), t.z()}};
}

bool vec3i_meta(const openvdb::MetaMap& meta, const char* name, glm::ivec3& out) {
    if (auto v = meta.getMetadata<openvdb::Vec3IMetadata>(name)) {
        out = {v->value().x(), v->value().y(), v->value().z()};
        return true;
    }
    return false;
}

// What one file says before its voxels are read.
struct FrameHeader {
    std::string path;
    long long number = 0;
    std::string grid_name;
    std::string grid_class;
    bool half_float = false;
    Placement placement;
    VoxelBox active;            // active voxels of the velocity grid
    bool has_base_resolution = false;
    glm::ivec3 base_resolution{0};
    double frame_rate = 0.0;    // 0: none recorded
    bool mantaflow = false;     // Blender's fluid cache: the velocity grid carries file_voxel_size
};

struct ActiveVoxels {
    std::int64_t count = 0;
    VoxelBox box;
};

// The active voxels of a grid whose metadata `grid` is: what OpenVDB's writer records
// (file_voxel_count, file_bbox_min/max), else counted from the grid's voxels, read from `file`.
ActiveVoxels active_voxels_of(openvdb::io::File& file, const openvdb::GridBase& grid) {
    const auto count = grid.getMetadata<openvdb::Int64Metadata>("file_voxel_count");
    if (count && count->value() == 0) return {};
    glm::ivec3 lo, hi;
    if (count && vec3i_meta(grid, "file_bbox_min", lo) && vec3i_meta(grid, "file_bbox_max", hi))
        return {count->value(), {lo, hi}};
    const openvdb::GridBase::Ptr voxels = file.readGrid(grid.getName());
    const openvdb::CoordBBox b = voxels->evalActiveVoxelBoundingBox();
    if (b.empty()) return {};
    return {std::int64_t(voxels->activeVoxelCount()),
            {{b.min().x(), b.min().y(), b.min().z()}, {b.max().x(), b.max().y(), b.max().z()}}};
}

FrameHeader read_header(const FrameFile& nf, const std::string& wanted) {
    FrameHeader h;
    h.path = nf.path;
    h.number = nf.number;
    auto file = open_vdb(nf.path);
    try {
        const openvdb::GridPtrVecPtr grids = file->readAllGridMetadata();
        const openvdb::GridBase::Ptr grid = pick_grid(nf.path, *grids, wanted);
        h.grid_name = grid->getName();
        h.grid_class = class_name(*grid);
        h.half_float = grid->saveFloatAsHalf();
        h.placement = placement_of(nf.path, *grid);
        h.has_base_resolution = vec3i_meta(*grid, "file_base_resolution", h.base_resolution);
        if (auto r = grid->getMetadata<openvdb::DoubleMetadata>("frame_rate")) h.frame_rate = r->value();
        else if (auto rf = grid->getMetadata<openvdb::FloatMetadata>("frame_rate")) h.frame_rate = rf->value();
        h.mantaflow = bool(grid->getMetadata<openvdb::FloatMetadata>("file_voxel_size")) ||
                      bool(grid->getMetadata<openvdb::DoubleMetadata>("file_voxel_size"));
        h.active = active_voxels_of(*file, *grid).box;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(vdb_error(nf.path, e));
    }
    return h;
}

// The placement exactly as the file holds it. A metadata-only read hands back a copy of the grid,
// and OpenVDB's Transform copy rebuilds the map from its matrix, so the voxel size comes back as
// sqrt(h * h), an ulp or so off h (and the origin as 1.7e-18 instead of 0). The grid read itself
// keeps the transform as written. Read whole, not with delayed loading: that skips leaf buffers by
// the sizes of the file's delayed-load table, which the check cannot tie to the buffers, and a
// damaged table puts OpenVDB's reading out of step with the file.
Placement placement_as_written(const FrameHeader& h) {
    auto file = open_vdb(h.path);
    try {
        return placement_of(h.path, *file->readGrid(h.grid_name));
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(vdb_error(h.path, e));
    }
}

void check_consistent(const FrameHeader& first, const FrameHeader& h) {
    if (h.grid_name != first.grid_name)
        throw Error(h.path + ": velocity grid is '" + h.grid_name + "' but " + first.path + " has '" +
                    first.grid_name + "'; name one with --grid");
    if (h.grid_class != first.grid_class)
        throw Error(h.path + ": grid class " + h.grid_class + " differs from " + first.path + " (" +
                    first.grid_class + ")");
    const double tol = 1e-6 * first.placement.voxel_size;
    if (std::abs(h.placement.voxel_size - first.placement.voxel_size) > tol ||
        glm::any(glm::greaterThan(glm::abs(h.placement.translation - first.placement.translation), glm::dvec3(tol))))
        throw Error(h.path + ": transform differs from " + first.path +
                    " (voxel size or translation); a sequence must share one grid");
}

// ---- the dense domain ----

struct DomainChoice {
    VdbDomainRule rule;
    VoxelBox box;
    std::string reason;
};

DomainChoice choose_domain(const std::vector<FrameHeader>& headers, const VdbReadOptions& options,
                           bool staggered) {
    VoxelBox active;
    for (const auto& h : headers) active = active.united(h.active);
    // A staggered face at a grid's lowest active voxel also feeds the centre of the voxel below it;
    // only the active rule widens for it. A writer's box (or the user's) is the simulation's own
    // domain, whose lowest faces are walls: no voxel is added outside it for them.
    VoxelBox needed = active;
    if (staggered && !active.empty()) needed.min -= 1;
    const std::string active_text = "union of active boxes " + active.describe() +
                                    (staggered ? ", one voxel lower on each axis for the staggered faces" : "");

    const bool all_have_resolution =
        std::all_of(headers.begin(), headers.end(), [&](const FrameHeader& h) {
            return h.has_base_resolution && h.base_resolution == headers.front().base_resolution;
        });
    auto resolution_box = [&]() -> VoxelBox {
        const glm::ivec3 r = headers.front().base_resolution;
        if (glm::any(glm::lessThan(r, glm::ivec3(1))))
            throw Error(headers.front().path + ": file_base_resolution is not positive");
        return {glm::ivec3(0), r - 1};
    };

    switch (options.domain) {
        case VdbDomainRule::user_box:
            if (options.box.empty()) throw Error("vdb domain box " + options.box.describe() + " is empty");
            return {VdbDomainRule::user_box, options.box,
                    "the box given" + std::string(options.box.contains(active) ? "" : "; active voxels outside it are dropped")};
        case VdbDomainRule::base_resolution:
            for (const auto& h : headers)
                if (!h.has_base_resolution)
                    throw Error(h.path + ": grid '" + h.grid_name +
                                "' has no file_base_resolution metadata; use the active or a box domain");
            if (!all_have_resolution)
                throw Error("vdb: file_base_resolution differs between the files");
            return {VdbDomainRule::base_resolution, resolution_box(),
                    "file_base_resolution recorded by the writer" +
                        std::string(resolution_box().contains(active) ? "" : "; active voxels outside it are dropped")};
        case VdbDomainRule::active_union:
            break;
        case VdbDomainRule::automatic:
            if (all_have_resolution) {
                const VoxelBox base = resolution_box();
                if (base.contains(active))
                    return {VdbDomainRule::base_resolution, base,
                            "file_base_resolution recorded by the writer; every active voxel lies inside"};
                return {VdbDomainRule::base_resolution, base.united(active),
                        "file_base_resolution " + base.describe() + " grown to hold the union of active boxes " +
                            active.describe()};
            }
            break;
    }
    if (needed.empty())
        throw Error(headers.front().path + ": the velocity grid has no active voxel in any frame; give a domain box");
    return {VdbDomainRule::active_union, needed, active_text};
}

// ---- voxels ----

// One frame on `domain`: inactive voxels (and tiles) take the background; staggered
// faces become centres: centre(i).x = (face(i).x + face(i+1).x) / 2, since OpenVDB
// stores at voxel i the x-component on the face at i - 1/2 (its StaggeredBoxSampler
// reads x at i + 1/2 for a centre at i). Likewise y and z.
template <typename GridT>
Frame densify(const GridT& grid, const VoxelBox& domain, bool staggered) {
    VoxelBox read = domain;
    if (staggered) read.max += 1;  // the upper faces of the domain's last voxels
    const glm::ivec3 rd = read.dims();
    const auto bg = grid.background();
    std::vector<glm::vec3> faces(std::size_t(rd.x) * rd.y * rd.z, glm::vec3(float(bg.x()), float(bg.y()), float(bg.z())));
    auto at = [&](int x, int y, int z) -> glm::vec3& {
        return faces[std::size_t(x - read.min.x) + std::size_t(rd.x) * (std::size_t(y - read.min.y) +
                                                                        std::size_t(rd.y) * std::size_t(z - read.min.z))];
    };
    const openvdb::CoordBBox read_bbox(openvdb::Coord(read.min.x, read.min.y, read.min.z),
                                       openvdb::Coord(read.max.x, read.max.y, read.max.z));
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const auto& v = *it;
        const glm::vec3 value(float(v.x()), float(v.y()), float(v.z()));
        if (it.isVoxelValue()) {
            const openvdb::Coord c = it.getCoord();
            if (read_bbox.isInside(c)) at(c.x(), c.y(), c.z()) = value;
            continue;
        }
        openvdb::CoordBBox tile;
        it.getBoundingBox(tile);
        tile.intersect(read_bbox);
        if (tile.empty()) continue;
        for (int z = tile.min().z(); z <= tile.max().z(); ++z)
            for (int y = tile.min().y(); y <= tile.max().y(); ++y)
                for (int x = tile.min().x(); x <= tile.max().x(); ++x) at(x, y, z) = value;
    }
    if (!staggered) return faces;

    const glm::ivec3 d = domain.dims();
    Frame centres(std::size_t(d.x) * d.y * d.z);
    std::size_t i = 0;
    for (int z = domain.min.z; z <= domain.max.z; ++z)
        for (int y = domain.min.y; y <= domain.max.y; ++y)
            for (int x = domain.min.x; x <= domain.max.x; ++x, ++i) {
                const glm::vec3& f = at(x, y, z);
                centres[i] = 0.5f * glm::vec3(f.x + at(x + 1, y, z).x, f.y + at(x, y + 1, z).y, f.z + at(x, y, z + 1).z);
            }
    return centres;
}

Frame read_frame(const FrameHeader& h, const VoxelBox& domain, bool staggered, float scale) {
    auto file = open_vdb(h.path);
    const auto scaled = [scale](Frame frame) {
        if (scale != 1.0f)
            for (glm::vec3& v : frame) v *= scale;
        return frame;
    };
    try {
        const openvdb::GridBase::Ptr base = file->readGrid(h.grid_name);
        if (auto g = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base)) return scaled(densify(*g, domain, staggered));
        if (auto g = openvdb::gridPtrCast<openvdb::Vec3DGrid>(base)) return scaled(densify(*g, domain, staggered));
        throw Error(h.path + ": grid '" + h.grid_name + "' has tree type " + base->type() +
                    ", not a standard Vec3f or Vec3d grid");
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(vdb_error(h.path, e));
    }
}

// One scalar grid's voxels (cell-centred) on `domain`; inactive voxels take the background.
ScalarFrame densify_scalar(const openvdb::FloatGrid& grid, const VoxelBox& domain) {
    const glm::ivec3 d = domain.dims();
    ScalarFrame out(std::size_t(d.x) * d.y * d.z, grid.background());
    const openvdb::CoordBBox box(openvdb::Coord(domain.min.x, domain.min.y, domain.min.z),
                                 openvdb::Coord(domain.max.x, domain.max.y, domain.max.z));
    auto at = [&](int x, int y, int z) -> float& {
        return out[std::size_t(x - domain.min.x) +
                   std::size_t(d.x) * (std::size_t(y - domain.min.y) + std::size_t(d.y) * std::size_t(z - domain.min.z))];
    };
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        openvdb::CoordBBox cells;
        it.getBoundingBox(cells);  // a voxel's box is itself
        cells.intersect(box);
        if (cells.empty()) continue;
        for (int z = cells.min().z(); z <= cells.max().z(); ++z)
            for (int y = cells.min().y(); y <= cells.max().y(); ++y)
                for (int x = cells.min().x(); x <= cells.max().x(); ++x) at(x, y, z) = *it;
    }
    return out;
}

// The float grid `name` of one file, on the velocity's domain; refuses a missing grid, another
// value type, or a transform other than the velocity's.
ScalarFrame read_scalar_frame(const FrameHeader& h, const std::string& name, const VoxelBox& domain) {
    auto file = open_vdb(h.path);
    try {
        const openvdb::GridPtrVecPtr grids = file->readAllGridMetadata();
        const auto named = std::find_if(grids->begin(), grids->end(), [&](const auto& g) { return g->getName() == name; });
        if (named == grids->end())
            throw Error(h.path + ": no grid named '" + name + "' to loop; the file has " + list_grids(*grids));
        if ((*named)->valueType() != "float")
            throw Error(h.path + ": grid '" + name + "' holds " + (*named)->valueType() +
                        " values; a looped channel must be a float grid");
        const Placement p = placement_of(h.path, **named);
        const double tol = 1e-6 * h.placement.voxel_size;
        if (std::abs(p.voxel_size - h.placement.voxel_size) > tol ||
            glm::any(glm::greaterThan(glm::abs(p.translation - h.placement.translation), glm::dvec3(tol))))
            throw Error(h.path + ": grid '" + name + "' is placed differently from the velocity grid '" + h.grid_name +
                        "' (voxel size or translation); a looped channel must share the velocity's voxels");
        const openvdb::GridBase::Ptr base = file->readGrid(name);
        if (auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(base)) return densify_scalar(*g, domain);
        throw Error(h.path + ": grid '" + name + "' has tree type " + base->type() + ", not a standard float grid");
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(vdb_error(h.path, e));
    }
}

template <class Values>
Values interpolate(const Values& a, const Values& b, float w) {
    Values out(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) out[i] = (1.0f - w) * a[i] + w * b[i];
    return out;
}

}  // namespace

std::vector<VdbGridInfo> list_vdb_grids(const std::string& path) {
    auto file = open_vdb(path);
    std::vector<VdbGridInfo> out;
    try {
        const openvdb::GridPtrVecPtr grids = file->readAllGridMetadata();  // held: the loop must not outlive it
        for (const auto& g : *grids) {
            const ActiveVoxels active = active_voxels_of(*file, *g);
            out.push_back({g->getName(), g->valueType(), class_name(*g), active.count, active.box});
        }
    } catch (const std::exception& e) {
        throw Error(vdb_error(path, e));
    }
    return out;
}

namespace {

// The two most recently read files of one channel: a filled gap and its neighbours read each file once.
template <class Values>
class RecentFiles {
public:
    template <class Read>
    std::shared_ptr<const Values> get(int file, const Read& read_file) {
        for (const auto& r : recent_)
            if (r.first == file) return r.second;
        recent_[1] = recent_[0];
        recent_[0] = {file, read_file(file)};
        return recent_[0].second;
    }

private:
    std::pair<int, std::shared_ptr<const Values>> recent_[2] = {{-1, nullptr}, {-1, nullptr}};
};

}  // namespace

// Everything the metadata pass decides: files, domain, grid, and which files make each frame.
struct VdbFrameSource::Plan {
    std::vector<FrameHeader> headers;
    VoxelBox domain;
    bool staggered = false;
    float velocity_scale = 1.0f;  // applied to every velocity read
    Grid grid;
    double fps = 24.0;
    VdbReadReport report;
    struct Slot {
        int file = 0;       // headers index of the frame, or of the earlier neighbour of a filled gap
        int next = -1;      // the later neighbour of a filled gap; -1 for a frame read as it is
        float weight = 0;   // of `next` in the interpolation
    };
    std::vector<Slot> slots;  // one per output frame

    // Frame `index` of a channel read by `read_file` (a filled gap interpolates its two files).
    template <class Values, class Read>
    std::shared_ptr<const Values> slot_frame(int index, RecentFiles<Values>& recent, const Read& read_file) const {
        if (index < 0 || index >= int(slots.size()))
            throw Error("vdb: frame " + std::to_string(index) + " requested; the sequence has " +
                        std::to_string(slots.size()) + " frames");
        const Slot& slot = slots[std::size_t(index)];
        const std::shared_ptr<const Values> a = recent.get(slot.file, read_file);
        if (slot.next < 0) return a;
        const std::shared_ptr<const Values> b = recent.get(slot.next, read_file);
        return std::make_shared<const Values>(interpolate(*a, *b, slot.weight));
    }
};

// The velocity's recently read files.
struct VdbFrameSource::Recent {
    RecentFiles<Frame> files;
};

// A float grid of the cache, on the velocity's domain, frame for frame with it.
class VdbFrameSource::ScalarChannel final : public ScalarSource {
public:
    ScalarChannel(std::shared_ptr<const Plan> plan, std::string name) : plan_(std::move(plan)), name_(std::move(name)) {
        recent_.get(0, [this](int file) { return read(file); });  // a grid missing from the first file is named now (and the file kept)
    }
    const std::string& name() const override { return name_; }
    const Grid& grid() const override { return plan_->grid; }
    int frame_count() const override { return int(plan_->slots.size()); }
    std::shared_ptr<const ScalarFrame> load(int index) override {
        return plan_->slot_frame(index, recent_, [this](int file) { return read(file); });
    }

private:
    std::shared_ptr<const ScalarFrame> read(int file) const {
        const FrameHeader& h = plan_->headers[std::size_t(file)];
        auto frame = std::make_shared<const ScalarFrame>(read_scalar_frame(h, name_, plan_->domain));
        validate_scalar_frame(plan_->grid, *frame, h.path + ": grid '" + name_ + "'");
        return frame;
    }

    std::shared_ptr<const Plan> plan_;
    std::string name_;
    RecentFiles<ScalarFrame> recent_;
};

namespace {

std::string number_text(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace

VdbFrameSource::VdbFrameSource(const std::string& input, const VdbReadOptions& options)
    : plan_(std::make_shared<Plan>()), recent_(std::make_unique<Recent>()) {
    if (options.fps != 0.0 && !(std::isfinite(options.fps) && options.fps > 0.0))
        throw Error(input + ": frame rate " + number_text(options.fps) + " must be > 0 (or 0 for the files' own)");
    FrameFileOptions find;
    find.allow_gaps = options.fill_gaps;
    find.gap_advice = "fill gaps by interpolation with --fill-gaps (fill_gaps)";
    const std::vector<FrameFile> files = find_frame_files(input, "vdb", find);
    // Empty unless fill_gaps; refuses numbering no fill could bridge before any file is opened.
    const std::vector<long long> missing = missing_frame_numbers(files);

    Plan& p = *plan_;
    p.headers.reserve(files.size());
    for (const auto& f : files) {
        p.headers.push_back(read_header(f, options.grid));
        check_consistent(p.headers.front(), p.headers.back());
    }
    // The sequence's grid is the first file's; the others agree with it to within check_consistent's tolerance.
    p.headers.front().placement = placement_as_written(p.headers.front());
    const FrameHeader& first = p.headers.front();
    p.staggered = first.grid_class == openvdb::GridBase::gridClassToString(openvdb::GRID_STAGGERED);
    const DomainChoice domain = choose_domain(p.headers, options, p.staggered);
    p.domain = domain.box;

    const double h = first.placement.voxel_size;
    p.grid.dims = domain.box.dims();
    // OpenVDB puts voxel (i, j, k)'s centre at index-to-world(i, j, k); ours is origin + (i + 1/2) h.
    p.grid.origin = first.placement.translation + (glm::dvec3(domain.box.min) - 0.5) * h;
    p.grid.voxel_size = h;
    p.grid.validate();

    VdbReadReport& r = p.report;
    r.grid_name = first.grid_name;
    r.grid_class = first.grid_class;
    r.staggered = p.staggered;
    r.half_float = first.half_float;
    r.domain_rule = domain.rule;
    r.domain = domain.box;
    r.domain_reason = domain.reason;
    if (options.fps > 0.0) {
        p.fps = options.fps;
        r.fps_source = "the option (" + number_text(options.fps) + ")";
    } else if (first.frame_rate > 0.0 && std::isfinite(first.frame_rate)) {
        p.fps = first.frame_rate;
        r.fps_source = "file metadata frame_rate (" + number_text(first.frame_rate) + ")";
    } else {
        p.fps = 24.0;
        r.fps_source = "the default, 24 (the files record none; set it with --fps)";
    }

    if (!(std::isfinite(options.mantaflow_time_scale) && options.mantaflow_time_scale > 0.0))
        throw Error(input + ": Mantaflow time scale " + number_text(options.mantaflow_time_scale) + " must be > 0");
    const bool mantaflow = options.velocity_unit == VdbVelocityUnit::mantaflow ||
                           (options.velocity_unit == VdbVelocityUnit::automatic && first.mantaflow);
    if (mantaflow) {
        p.velocity_scale = float(2.5 * h * options.mantaflow_time_scale);
        r.velocity_unit = VdbVelocityUnit::mantaflow;
        r.velocity_unit_reason =
            "Mantaflow's grid cells per time unit (" +
            std::string(options.velocity_unit == VdbVelocityUnit::mantaflow ? "the option"
                                                                             : "Blender's fluid cache: file_voxel_size metadata") +
            "), x 2.5 x voxel size x time scale " + number_text(options.mantaflow_time_scale) + " = " +
            number_text(p.velocity_scale) + " to world units per second" +
            (options.mantaflow_time_scale == 1.0
                 ? "; the cache does not record the domain's Time Scale: 1 assumed, set it with --mantaflow-time-scale "
                   "(mantaflow_time_scale)"
                 : "");
    } else {
        r.velocity_unit = VdbVelocityUnit::world_per_second;
        r.velocity_unit_reason = std::string("world units per second, as stored (") +
                                 (options.velocity_unit == VdbVelocityUnit::world_per_second ? "the option" : "no Mantaflow metadata") +
                                 ")";
    }
    r.velocity_scale = p.velocity_scale;

    for (std::size_t i = 0; i < p.headers.size(); ++i) {
        if (i > 0) {  // frames between two files exist only with fill_gaps (checked above)
            const long long prev = p.headers[i - 1].number, next = p.headers[i].number;
            for (long long n = prev + 1; n < next; ++n) {
                p.slots.push_back({int(i) - 1, int(i), float(n - prev) / float(next - prev)});
                r.frame_numbers.push_back(n);
            }
        }
        p.slots.push_back({int(i), -1, 0.0f});
        r.frame_numbers.push_back(p.headers[i].number);
        r.files.push_back(p.headers[i].path);
    }
    r.filled_frames = missing;
}

VdbFrameSource::~VdbFrameSource() = default;

const Grid& VdbFrameSource::grid() const { return plan_->grid; }
double VdbFrameSource::fps() const { return plan_->fps; }
int VdbFrameSource::frame_count() const { return int(plan_->slots.size()); }
const VdbReadReport& VdbFrameSource::report() const { return plan_->report; }

std::shared_ptr<const Frame> VdbFrameSource::load(int index) {
    return plan_->slot_frame(index, recent_->files, [this](int file) {
        const FrameHeader& h = plan_->headers[std::size_t(file)];
        auto frame = std::make_shared<const Frame>(read_frame(h, plan_->domain, plan_->staggered, plan_->velocity_scale));
        validate_frame(plan_->grid, *frame, h.path);
        return frame;
    });
}

std::unique_ptr<ScalarSource> VdbFrameSource::scalar_channel(const std::string& name) const {
    return std::make_unique<ScalarChannel>(plan_, name);
}

VdbSequence read_vdb_sequence(const std::string& input, const VdbReadOptions& options) {
    VdbFrameSource source(input, options);
    VdbFrameSource::Plan& p = *source.plan_;
    // Files are independent: read them on all cores, then fill the gaps in order.
    std::vector<Frame> files(p.headers.size());
    tbb::parallel_for(std::size_t(0), files.size(), [&](std::size_t i) {
        files[i] = read_frame(p.headers[i], p.domain, p.staggered, p.velocity_scale);
        validate_frame(p.grid, files[i], p.headers[i].path);
    });
    VdbSequence out;
    out.sequence.grid = p.grid;
    out.sequence.fps = p.fps;
    out.sequence.frames.reserve(p.slots.size());
    for (std::size_t k = 0; k < p.slots.size(); ++k) {
        const VdbFrameSource::Plan::Slot& slot = p.slots[k];
        Frame& a = files[std::size_t(slot.file)];
        if (slot.next >= 0) {
            out.sequence.frames.push_back(interpolate(a, files[std::size_t(slot.next)], slot.weight));
            continue;
        }
        // A file right before a gap is still needed by the filled frames that follow it.
        const bool needed_later = k + 1 < p.slots.size() && p.slots[k + 1].next >= 0;
        out.sequence.frames.push_back(needed_later ? a : std::move(a));
    }
    out.report = p.report;
    return out;
}

}  // namespace loopfield::io
