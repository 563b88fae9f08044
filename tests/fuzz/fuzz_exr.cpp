// OpenEXR atlas frames (io::read_exr_info, io::read_exr_frame), from a file holding the
// input: once as a file with loopfield attributes (nothing stated), once as a plain atlas
// with tiles per row and slice count stated (taken from the input's last byte). io/src/exr_check.cpp
// checks the header's sizes before OpenEXR reads them; the run's malloc limit holds it to that.
#include "fuzz_common.hpp"
#include "loopfield/io/exr.hpp"

namespace {

void read(const std::string& path, const loopfield::io::ExrReadOptions& options) {
    using namespace loopfield;
    try {
        // A compressed atlas of a few bytes may stand for a huge frame (compression, not a bug): as
        // for assets, frames of more than 2^22 voxels are not decoded.
        if (io::read_exr_info(path, options).grid.voxel_count() > (std::size_t(1) << 22)) return;
    } catch (const Error&) {
        return;
    }
    try {
        io::ExrFrameInfo info;
        const Frame frame = io::read_exr_frame(path, options, &info);
        validate_frame(info.grid, frame, path);
    } catch (const Error&) {
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = loopfield::fuzz::temp_file("input.exr").write(data, size);
    read(path, {});
    loopfield::io::ExrReadOptions plain;
    const unsigned b = size > 8 ? data[size - 1] : 0;  // the last byte: rarely part of a header
    plain.tiles_x = 1 + int(b & 7);
    plain.slices = 1 + int(b >> 3);
    read(path, plain);
    return 0;
}
