// loopfield io — private helpers shared by the glTF reader and writers.
#pragma once

#include <string>

#include <tiny_gltf.h>

namespace loopfield::io::gltf_detail {

/// Loads .gltf or .glb (told apart by the 'glTF' magic, not the extension).
/// Images are not decoded: a flow line needs none. Throws Error naming the file.
tinygltf::Model load_model(const std::string& path);

/// Writes .glb when `path` ends in .glb (any case), else .gltf with the buffer
/// embedded as a data URI; through a temporary file renamed into place.
void save_model(const std::string& path, const tinygltf::Model& model);

}  // namespace loopfield::io::gltf_detail
