#include "loopfield/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "loopfield/error.hpp"

namespace loopfield {

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
    // A unique temporary name beside the target, so the final rename stays on one file system.
    std::random_device entropy;
    const std::string temp = path + ".tmp-" + std::to_string(entropy()) + std::to_string(entropy());
    try {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error(path + ": cannot create temporary file " + temp + ": " + std::strerror(errno));
        write(out);
        out.flush();
        if (!out) throw Error(path + ": write failed: " + std::strerror(errno));
        out.close();
        if (!out) throw Error(path + ": closing the temporary file failed");
        if (std::rename(temp.c_str(), path.c_str()) != 0)
            throw Error(path + ": cannot rename temporary file into place: " + std::strerror(errno));
    } catch (...) {
        std::remove(temp.c_str());
        throw;
    }
}

}  // namespace loopfield
