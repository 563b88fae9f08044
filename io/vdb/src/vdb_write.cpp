// Writing one dense frame as a sparse OpenVDB vector grid. One of the two files that include OpenVDB.
#include "loopfield/io/vdb.hpp"

#include <cmath>

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include "loopfield/atomic_file.hpp"
#include "loopfield/channels.hpp"
#include "loopfield/error.hpp"

namespace loopfield::io {
namespace {

void validate(const std::string& path, const Grid& grid, const Frame& frame, const VdbWriteOptions& o) {
    if (path.empty()) throw Error("vdb: output path is empty");
    grid.validate();
    validate_frame(grid, frame, path);
    if (o.grid_name.empty()) throw Error(path + ": grid name is empty");
    if (!(std::isfinite(o.tolerance) && o.tolerance >= 0.0f))
        throw Error(path + ": tolerance " + std::to_string(o.tolerance) + " must be finite and >= 0");
    if (!(std::isfinite(o.fps) && o.fps > 0.0))
        throw Error(path + ": frame rate " + std::to_string(o.fps) + " must be finite and > 0");
    if (o.loop_length < 0) throw Error(path + ": loop length " + std::to_string(o.loop_length) + " must be >= 0");
    if (o.loop_length > 0 && (o.frame_index < 0 || o.frame_index >= o.loop_length))
        throw Error(path + ": frame index " + std::to_string(o.frame_index) + " is outside the loop [0, " +
                    std::to_string(o.loop_length) + ")");
}

openvdb::Vec3SGrid::Ptr make_grid(const Grid& grid, const Frame& frame, const VdbWriteOptions& o) {
    auto vdb = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    vdb->setName(o.grid_name);
    // OpenVDB puts voxel (i, j, k)'s centre at index-to-world(i, j, k); ours sits at origin + (i + 1/2) h.
    auto xf = openvdb::math::Transform::createLinearTransform(grid.voxel_size);
    const glm::dvec3 centre0 = grid.voxel_center(0, 0, 0);
    xf->postTranslate(openvdb::Vec3d(centre0.x, centre0.y, centre0.z));
    vdb->setTransform(xf);
    vdb->setGridClass(openvdb::GRID_UNKNOWN);                      // cell-centred, not staggered
    vdb->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);       // a velocity, as Houdini's vel
    vdb->setSaveFloatAsHalf(o.half_float);

    const float tol2 = o.tolerance * o.tolerance;
    auto acc = vdb->getAccessor();
    std::size_t i = 0;
    for (int z = 0; z < grid.dims.z; ++z)
        for (int y = 0; y < grid.dims.y; ++y)
            for (int x = 0; x < grid.dims.x; ++x, ++i) {
                const glm::vec3& v = frame[i];
                const float m2 = v.x * v.x + v.y * v.y + v.z * v.z;
                if (m2 > tol2 || (o.tolerance == 0.0f && m2 > 0.0f))
                    acc.setValue(openvdb::Coord(x, y, z), openvdb::Vec3s(v.x, v.y, v.z));
            }

    // The full domain, so a reader restores the grid however sparse the frame is (Blender's key).
    vdb->insertMeta("file_base_resolution", openvdb::Vec3IMetadata(openvdb::Vec3i(grid.dims.x, grid.dims.y, grid.dims.z)));
    vdb->insertMeta("frame_rate", openvdb::DoubleMetadata(o.fps));
    vdb->insertMeta("frame_index", openvdb::Int32Metadata(o.frame_index));
    if (o.loop_length > 0) vdb->insertMeta("loop_length", openvdb::Int32Metadata(o.loop_length));
    vdb->setCreator("loopfield");
    return vdb;
}

// A scalar channel as a fog volume on the velocity's transform; voxels equal to 0 stay inactive.
openvdb::FloatGrid::Ptr make_scalar_grid(const Grid& grid, const VdbScalarGrid& channel, const openvdb::GridBase& velocity,
                                         const VdbWriteOptions& o) {
    auto vdb = openvdb::FloatGrid::create(0.0f);
    vdb->setName(channel.name);
    vdb->setTransform(velocity.transform().copy());
    vdb->setGridClass(openvdb::GRID_FOG_VOLUME);
    vdb->setSaveFloatAsHalf(o.half_float);
    auto acc = vdb->getAccessor();
    std::size_t i = 0;
    for (int z = 0; z < grid.dims.z; ++z)
        for (int y = 0; y < grid.dims.y; ++y)
            for (int x = 0; x < grid.dims.x; ++x, ++i)
                if ((*channel.frame)[i] != 0.0f) acc.setValue(openvdb::Coord(x, y, z), (*channel.frame)[i]);
    for (auto it = velocity.beginMeta(); it != velocity.endMeta(); ++it)
        if (it->first != "name" && it->first != "class" && it->first != "vector_type" && it->first != "is_saved_as_half_float")
            vdb->insertMeta(it->first, *it->second);
    return vdb;
}

}  // namespace

void write_vdb_frame(const std::string& path, const Grid& grid, const Frame& frame, const VdbWriteOptions& options,
                     const std::vector<VdbScalarGrid>& scalars) {
    validate(path, grid, frame, options);
    for (std::size_t c = 0; c < scalars.size(); ++c) {
        const VdbScalarGrid& s = scalars[c];
        if (s.name.empty() || !s.frame) throw Error(path + ": scalar grid " + std::to_string(c) + " has no name or no frame");
        if (s.name == options.grid_name) throw Error(path + ": scalar grid '" + s.name + "' has the velocity grid's name");
        for (std::size_t d = 0; d < c; ++d)
            if (scalars[d].name == s.name) throw Error(path + ": two scalar grids are named '" + s.name + "'");
        validate_scalar_frame(grid, *s.frame, path + ": grid '" + s.name + "'");
    }
    openvdb::initialize();
    openvdb::GridCPtrVec grids{make_grid(grid, frame, options)};
    for (const VdbScalarGrid& s : scalars) grids.push_back(make_scalar_grid(grid, s, *grids.front(), options));

    // Through io::Stream on the atomic writer's stream, whose failures the writer sees (io::File
    // writes through an ofstream of its own and ignores them: a full disk left a truncated file).
    write_file_atomically(path, [&](std::ostream& out) {
        try {
            openvdb::io::Stream file(out);
            const uint32_t codec = openvdb::io::Archive::hasBloscCompression() ? openvdb::io::COMPRESS_BLOSC
                                                                               : openvdb::io::COMPRESS_ZIP;
            file.setCompression(codec | openvdb::io::COMPRESS_ACTIVE_MASK);
            file.write(grids);
        } catch (const Error&) {
            throw;
        } catch (const std::exception& e) {
            throw Error(path + ": writing the VDB file failed (" + e.what() + ")");
        }
    });
}

}  // namespace loopfield::io
