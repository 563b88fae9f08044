// glTF / GLB flow lines (io::read_gltf_flowline_with_hints, tinygltf underneath), from a file
// holding the input. The reader picks binary or JSON by the magic 'glTF'. Buffers a .gltf
// names by relative URI are looked up beside the file, in this process's private directory.
#include "fuzz_common.hpp"
#include "loopfield/io/gltf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = loopfield::fuzz::temp_file("input.gltf").write(data, size);
    for (const char* name : {"", "flowline"}) {
        try {
            const loopfield::io::GltfFlowLine l = loopfield::io::read_gltf_flowline_with_hints(path, name);
            l.line.validate();  // what the reader returns is a valid line
            (void)loopfield::points_along(l.line, 5);
        } catch (const loopfield::Error&) {
        }
    }
    return 0;
}
