// bench_fidelity --json (issue 31): every row of every report as one object
// in one array, for scripts and CI to read instead of the text tables.
#include <nlohmann/json.hpp>

#include "shellik/baker/fidelity.h"

namespace shellik::baker {

std::string fidelity_json(const std::vector<FidelityReport>& reports,
                          const std::function<bool(const FidelityReport&, const FidelityRow&)>& is_default) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const FidelityReport& report : reports)
    for (const FidelityRow& r : report.rows) {
      // A stress script is warm playback of that script; the clean rows play the cycle.
      const bool clean = r.start == "cold" || r.start == "warm" || r.start == "dynamic" || r.start == "-";
      std::string method = r.method == "linear blend"      ? "linear"
                           : r.method == "oracle regional" ? "oracle_regional"
                                                           : r.method;
      nlohmann::ordered_json row = {
          {"set", report.set},
          {"level", r.level},
          {"level_vertices", r.level_vertices},
          {"method", method},
          {"start", clean ? r.start : std::string("warm")},
          {"handles", r.handles},
          {"script", clean ? std::string("clean") : r.start},
          {"regions", r.regions},
          {"loop", r.loop},
          {"mean", r.held_out.mean},
          {"max", r.held_out.max},
          {"aligned_mean", r.held_out.aligned_mean},
          {"aligned_max", r.held_out.aligned_max},
          {"iterations", r.mean_iterations},
          {"energy", r.held_out_energy},
          {"example_max", r.example_max},
      };
      if (is_default && is_default(report, r)) row["default"] = true;
      rows.push_back(std::move(row));
    }
  return rows.dump(1) + "\n";
}

}  // namespace shellik::baker
