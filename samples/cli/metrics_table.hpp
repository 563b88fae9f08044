// loopfield CLI — the metrics table printed by `metrics` and `demo`.
#pragma once

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "loopfield/metrics.hpp"

namespace loopfield::cli {

class MetricsTable {
public:
    void add(std::string name, const LoopMetrics& m) { rows_.emplace_back(std::move(name), m); }
    void print(std::FILE* out = stdout) const {
        std::fprintf(out, "%-24s %8s %8s %8s %8s %8s %8s\n", "", "seam", "peak", "energy", "fluct", "fluct", "diverg");
        std::fprintf(out, "%-24s %8s %8s %8s %8s %8s %8s\n", "", "ratio", "ratio", "kept", "kept", "worst", "ratio");
        for (const auto& [name, m] : rows_)
            std::fprintf(out, "%-24s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n", name.c_str(), m.seam_ratio,
                         m.voxel_peak_ratio, m.energy_retention, m.fluctuation_retention, m.fluctuation_retention_worst,
                         m.divergence_ratio);
    }

private:
    std::vector<std::pair<std::string, LoopMetrics>> rows_;
};

}  // namespace loopfield::cli
