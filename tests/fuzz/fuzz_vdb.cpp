// OpenVDB velocity caches (io::list_vdb_grids, io::read_vdb_sequence on one file), from a
// file holding the input. OpenVDB's own parser is not instrumented (a Debian library), but
// ASan still sees its heap and stack, and every exception it throws must arrive as
// loopfield::Error.
#include "fuzz_common.hpp"
#include "loopfield/io/vdb.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = loopfield::fuzz::temp_file("input_0001.vdb").write(data, size);
    try {
        (void)loopfield::io::list_vdb_grids(path);
    } catch (const loopfield::Error&) {
    }
    try {
        // A few kilobytes of VDB may state a domain of billions of voxels (sparse data in a large box,
        // which is what VDB is for): as for assets, frames of more than 2^22 voxels are not decoded.
        loopfield::io::VdbFrameSource source(path);
        if (source.grid().voxel_count() > (std::size_t(1) << 22)) return 0;
        const loopfield::io::VdbSequence s = loopfield::io::read_vdb_sequence(path);
        s.sequence.validate();
    } catch (const loopfield::Error&) {
    }
    return 0;
}
