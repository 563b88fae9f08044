// loopfield.h from C++: extern "C" linkage, and the version macros agree with the library.
#include "loopfield.h"
#include "loopfield_bake.h"

#include <cstdio>

int main() {
    if (lf_version() != LF_HEADER_VERSION) {
        std::printf("lf_version() %u != LF_HEADER_VERSION %u\n", lf_version(), LF_HEADER_VERSION);
        return 1;
    }
    // The header's triple is the project's (CMakeLists.txt `project(VERSION ...)`).
    if (LF_VERSION_MAJOR != PROJECT_MAJOR || LF_VERSION_MINOR != PROJECT_MINOR || LF_VERSION_PATCH != PROJECT_PATCH) {
        std::printf("loopfield.h says %d.%d.%d, the project %d.%d.%d\n", LF_VERSION_MAJOR, LF_VERSION_MINOR,
                    LF_VERSION_PATCH, PROJECT_MAJOR, PROJECT_MINOR, PROJECT_PATCH);
        return 1;
    }
    std::printf("loopfield %u.%u.%u\n", LF_VERSION_GET_MAJOR(lf_version()), LF_VERSION_GET_MINOR(lf_version()),
                LF_VERSION_GET_PATCH(lf_version()));
    return 0;
}
