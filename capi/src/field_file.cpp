#include "field_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace loopfield::bridge {

std::shared_ptr<const Field> open_field_file(const std::string& path) {
    try {
        return Field::open(path);
    } catch (const Error& e) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) throw FileError(e.what(), errno);
        ::close(fd);
        throw;
    }
}

}  // namespace loopfield::bridge
