// Unity VFX Graph .vf frames (io::read_vf), from a file holding the input.
#include "fuzz_common.hpp"
#include "loopfield/io/engine_formats.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = loopfield::fuzz::temp_file("input.vf").write(data, size);
    try {
        const loopfield::io::BoxFrame f = loopfield::io::read_vf(path);
        if (f.frame.size() != std::size_t(f.dims.x) * std::size_t(f.dims.y) * std::size_t(f.dims.z))
            loopfield::fuzz::bug("read_vf returned a frame whose size is not its dims");
        (void)loopfield::io::cubic_grid(f, path);
    } catch (const loopfield::Error&) {
    }
    return 0;
}
