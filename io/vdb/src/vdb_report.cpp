// The plain-data parts of loopfield::vdb (no OpenVDB here): boxes, rule names, the report text.
#include "loopfield/io/vdb.hpp"

#include <cstdint>
#include <filesystem>
#include <sstream>
#include <vector>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include "loopfield/error.hpp"

namespace loopfield::io {

bool VoxelBox::contains(const VoxelBox& o) const {
    if (o.empty()) return true;
    if (empty()) return false;
    return glm::all(glm::lessThanEqual(min, o.min)) && glm::all(glm::greaterThanEqual(max, o.max));
}

VoxelBox VoxelBox::united(const VoxelBox& o) const {
    if (o.empty()) return *this;
    if (empty()) return o;
    return {glm::min(min, o.min), glm::max(max, o.max)};
}

std::string VoxelBox::describe() const {
    if (empty()) return "empty";
    std::ostringstream s;
    const glm::ivec3 d = dims();
    s << "[" << min.x << ", " << min.y << ", " << min.z << "] -> [" << max.x << ", " << max.y << ", " << max.z
      << "] (" << d.x << " x " << d.y << " x " << d.z << ")";
    return s.str();
}

const char* to_string(VdbDomainRule rule) {
    switch (rule) {
        case VdbDomainRule::automatic: return "automatic";
        case VdbDomainRule::active_union: return "active";
        case VdbDomainRule::base_resolution: return "resolution";
        case VdbDomainRule::user_box: return "box";
    }
    return "?";
}

const char* to_string(VdbVelocityUnit unit) {
    switch (unit) {
        case VdbVelocityUnit::automatic: return "auto";
        case VdbVelocityUnit::world_per_second: return "world";
        case VdbVelocityUnit::mantaflow: return "mantaflow";
    }
    return "?";
}

VdbVelocityUnit parse_vdb_velocity_unit(const std::string& text) {
    for (VdbVelocityUnit u : {VdbVelocityUnit::automatic, VdbVelocityUnit::world_per_second, VdbVelocityUnit::mantaflow})
        if (text == to_string(u)) return u;
    throw Error("velocity unit: '" + text + "' is not one of auto, world, mantaflow");
}

void parse_vdb_domain(const std::string& text, VdbReadOptions& options) {
    if (text == "auto" || text == "automatic") {
        options.domain = VdbDomainRule::automatic;
        return;
    }
    if (text == "active") {
        options.domain = VdbDomainRule::active_union;
        return;
    }
    if (text == "resolution") {
        options.domain = VdbDomainRule::base_resolution;
        return;
    }
    std::vector<int> v;
    std::stringstream items(text);
    for (std::string item; std::getline(items, item, ',');) {
        std::size_t used = 0;
        int value = 0;
        try {
            value = std::stoi(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos) {
            v.clear();
            break;
        }
        v.push_back(value);
    }
    if (v.size() != 6)
        throw Error("vdb domain '" + text +
                    "': expected auto, active, resolution or a box of six integers i0,j0,k0,i1,j1,k1");
    const VoxelBox box{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    if (box.empty()) throw Error("vdb domain '" + text + "': the box is empty (a max corner below its min)");
    for (int a = 0; a < 3; ++a)
        if (std::int64_t(v[std::size_t(a + 3)]) - v[std::size_t(a)] + 1 > (1 << 24))
            throw Error("vdb domain '" + text + "': the box is more than 16777216 voxels along an axis");
    options.domain = VdbDomainRule::user_box;
    options.box = box;
}

std::string VdbReadReport::describe() const {
    namespace fs = std::filesystem;
    std::ostringstream s;
    s << "vdb: " << files.size() << " file" << (files.size() == 1 ? "" : "s");
    if (!files.empty()) {
        s << " " << fs::path(files.front()).filename().string();
        if (files.size() > 1) s << " .. " << fs::path(files.back()).filename().string();
    }
    if (!frame_numbers.empty())
        s << ", frames " << frame_numbers.front() << "-" << frame_numbers.back() << " (" << frame_numbers.size()
          << ")";
    s << "\nvdb: grid '" << grid_name << "', class " << grid_class << (half_float ? ", half float" : "")
      << (staggered ? "; staggered (MAC) faces averaged to voxel centres" : "");
    s << "\nvdb: domain " << domain.describe() << " by rule '" << to_string(domain_rule) << "': " << domain_reason;
    if (!filled_frames.empty()) {
        s << "\nvdb: filled missing frame" << (filled_frames.size() == 1 ? "" : "s");
        for (long long f : filled_frames) s << " " << f;
        s << " by linear interpolation of the nearest frames";
    }
    s << "\nvdb: frame rate from " << fps_source;
    s << "\nvdb: velocity in " << velocity_unit_reason;
    return s.str();
}

}  // namespace loopfield::io
