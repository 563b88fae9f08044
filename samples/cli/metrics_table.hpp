// loopfield CLI — the metrics table and JSON object printed by `metrics` and `demo`.
#pragma once

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "loopfield/metrics.hpp"

namespace loopfield::cli {

/// Every measure by name (the list of loopfield/metrics.hpp).
inline nlohmann::json metrics_json(const LoopMetrics& m) {
    nlohmann::json j = nlohmann::json::object();
    for_each_metric(m, [&](const char* name, auto value, const char*) { j[name] = value; });
    return j;
}

class MetricsTable {
public:
    void add(std::string name, const LoopMetrics& m) { rows_.emplace_back(std::move(name), m); }
    /// Three tables: one per list of DESIGN.md "Measuring a loop": how smooth the loop is and what it
    /// kept, then its own artefacts apart from the input's drift (each loop over input, 1: as the input);
    /// then the divergence in the outermost layer of voxels and off it.
    void print(std::FILE* out = stdout) const {
        std::fprintf(out, "%-24s %8s %8s %8s %8s %8s %8s\n", "", "seam", "peak", "energy", "fluct", "fluct", "diverg");
        std::fprintf(out, "%-24s %8s %8s %8s %8s %8s %8s\n", "", "ratio", "ratio", "kept", "kept", "worst", "ratio");
        for (const auto& [name, m] : rows_)
            std::fprintf(out, "%-24s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n", name.c_str(), m.seam_ratio,
                         m.voxel_peak_ratio, m.energy_retention, m.fluctuation_retention, m.fluctuation_retention_worst,
                         m.divergence_ratio);
        std::fprintf(out, "\n%-24s %8s %8s %8s %8s %8s\n", "artefacts, over input", "seam", "step", "detail", "high-k",
                     "diverg");
        std::fprintf(out, "%-24s %8s %8s %8s %8s %8s\n", "", "excess", "promin", "", "energy", "ratio");
        for (const auto& [name, m] : rows_)
            std::fprintf(out, "%-24s %8.3f %8.3f %8.3f %8.3f %8.3f\n", name.c_str(), m.seam_excess, m.step_prominence,
                         m.detail, m.high_k, m.divergence_ratio);
        std::fprintf(out, "\n%-24s %8s %8s %8s\n", "divergence, over input", "all", "interior", "faces");
        for (const auto& [name, m] : rows_)
            std::fprintf(out, "%-24s %8.3f %8.3f %8.3f\n", name.c_str(), m.divergence_ratio, m.divergence_interior_ratio,
                         m.divergence_faces_ratio);
    }

private:
    std::vector<std::pair<std::string, LoopMetrics>> rows_;
};

}  // namespace loopfield::cli
