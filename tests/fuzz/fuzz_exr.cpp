// OpenEXR atlas frames (io::read_exr_info, io::read_exr_frame), from a file holding the
// input: once as a file with loopfield attributes (nothing stated), once as a plain atlas
// with tiles per row and slice count stated (taken from the input's first byte).
#include "fuzz_common.hpp"
#include "loopfield/io/exr.hpp"

namespace {

// The known issue "exr-attribute-size": OpenEXR 3.1 (Header::readFrom) allocates and reads any
// header attribute at the size the file claims (up to 2 GiB) before anything checks it against
// the file's length, so a 1 KiB file makes Imf::InputFile ask for gigabytes (libFuzzer: slow
// units, then malloc-limit "out-of-memory"). True when every attribute of the (first) header
// fits in the file, or the header cannot be followed (OpenEXR refuses it cheaply then).
bool exr_attributes_fit(const std::uint8_t* d, std::size_t n) {
    if (!loopfield::fuzz::skip("exr-attribute-size")) return true;
    std::size_t p = 8;
    for (int attr = 0; attr < 1000 && p < n && d[p] != 0; ++attr) {
        for (int field = 0; field < 2; ++field) {  // name, type: NUL-terminated
            const void* z = std::memchr(d + p, 0, n - p);
            if (!z) return true;
            p = std::size_t(static_cast<const std::uint8_t*>(z) - d) + 1;
        }
        if (n - p < 4) return true;
        std::int32_t size;
        std::memcpy(&size, d + p, 4);
        p += 4;
        if (size < 0) return true;
        if (std::size_t(size) > n - p) return false;
        p += std::size_t(size);
    }
    return true;
}

void read(const std::string& path, const loopfield::io::ExrReadOptions& options) {
    using namespace loopfield;
    try {
        (void)io::read_exr_info(path, options);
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
    if (!exr_attributes_fit(data, size)) return 0;
    const std::string& path = loopfield::fuzz::temp_file("input.exr").write(data, size);
    read(path, {});
    loopfield::io::ExrReadOptions plain;
    const unsigned b = size > 8 ? data[size - 1] : 0;  // the last byte: rarely part of a header
    plain.tiles_x = 1 + int(b & 7);
    plain.slices = 1 + int(b >> 3);
    read(path, plain);
    return 0;
}
