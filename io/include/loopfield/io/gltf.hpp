// loopfield — glTF 2.0 at the edges: flow lines in, a debug scene of a bake out.
//
// A flow line is a mesh primitive of mode LINE_STRIP (3) or LINES (1) with a
// float VEC3 POSITION, placed by its node's world transform (DESIGN.md
// "Formats at the edges"). Both .gltf (JSON, buffers embedded or beside it)
// and .glb are read; the writer picks by the extension.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "loopfield/flowline.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::io {

/// A line read from glTF, with the custom per-vertex scalar attributes (names
/// starting with '_', float SCALAR, e.g. "_BLOCK_SIZE"), one value per point in
/// path order. loopfield reads these hints and returns them for tools to use;
/// it does not act on them itself: the bake, its blocks and the CLI ignore them.
struct GltfFlowLine {
    FlowLine line;
    std::string node;  // the node's name (may be empty)
    std::string mesh;  // the mesh's name (may be empty)
    std::map<std::string, std::vector<double>> hints;
};

/// Reads the flow line from `path`. With an empty `name`, the file must hold
/// exactly one line primitive; otherwise the line whose node or mesh is called
/// `name`. Points are in world coordinates (the node's world transform through
/// the default scene, or every root node when there is no scene). LINES whose
/// segments chain into one open path (shared indices or equal positions) are
/// read in path order, starting from the end that appears first in the buffer.
/// Throws Error naming the file: not glTF, no line primitive (listing the
/// meshes there), a name matching none or several (listing the lines there),
/// POSITION not float VEC3, LINES that do not chain into one path (branches,
/// pieces, a closed loop), or fewer than two distinct points.
GltfFlowLine read_gltf_flowline_with_hints(const std::string& path, const std::string& name = "");

/// The same, the line alone: what `loopfield bake --flowline-file` uses.
FlowLine read_gltf_flowline(const std::string& path, const std::string& name = "");

/// Writes one flow line as a LINE_STRIP mesh on a node called `name` (for
/// tools and tests; .gltf with the buffer embedded, or .glb).
void write_gltf_flowline(const std::string& path, const FlowLine& line, const std::string& name = "flowline");

/// A bake's set-up, to check in any glTF viewer.
struct DebugScene {
    Grid grid;                                    // drawn as the domain's wire box
    FlowLine flowline;                            // LINE_STRIP
    std::vector<Block> blocks;                    // wire cubes, one node each ("block 0", ...)
    std::vector<std::vector<glm::dvec3>> streamlines;  // LINE_STRIPs ("streamline 0", ...)
    std::string title = "loopfield bake";         // the scene's name
};

/// Writes the scene (.gltf with embedded buffer, or .glb by the extension):
/// nodes "domain", "flowline", "blocks" (children "block i") and
/// "streamlines" (children "streamline i"), each an unlit coloured line mesh
/// in world coordinates. Empty blocks and streamlines of fewer than two points
/// are skipped. Throws Error naming the file on an invalid grid or flow line.
void write_gltf_debug_scene(const std::string& path, const DebugScene& scene);

}  // namespace loopfield::io
