// NumPy .npy frames (io::read_npy), from a file holding the input: the reader is path-based.
#include "fuzz_common.hpp"
#include "loopfield/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = loopfield::fuzz::temp_file("input.npy").write(data, size);
    try {
        const loopfield::Sequence seq = loopfield::io::read_npy(path);
        seq.validate();  // what the reader returns is a valid sequence
    } catch (const loopfield::Error&) {
    }
    return 0;
}
