// Unreal .fga frames (io::read_fga, ASCII), from a file holding the input; what it reads is
// then placed on a cubic grid as the CLI does (cubic_grid), which may refuse it.
#include "fuzz_common.hpp"
#include "loopfield/io/engine_formats.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = loopfield::fuzz::temp_file("input.fga").write(data, size);
    try {
        const loopfield::io::BoxFrame f = loopfield::io::read_fga(path);
        if (f.frame.size() != std::size_t(f.dims.x) * std::size_t(f.dims.y) * std::size_t(f.dims.z))
            loopfield::fuzz::bug("read_fga returned a frame whose size is not its dims");
        const loopfield::Grid g = loopfield::io::cubic_grid(f, path);
        g.validate();
    } catch (const loopfield::Error&) {
    }
    return 0;
}
