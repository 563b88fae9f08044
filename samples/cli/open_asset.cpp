#include "open_asset.hpp"

#include "commands.hpp"
#include "loopfield/io/frame_files.hpp"

namespace loopfield::cli {

std::shared_ptr<const Field> open_asset(const std::string& command, const std::string& path) {
    if (io::lower_extension(path) != "lfld") throw UsageError(command + ": " + path + " is not an .lfld asset");
    return Field::open(path);
}

}  // namespace loopfield::cli
