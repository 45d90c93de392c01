// Shared by `anomalies` and `report`: options, the map as an inspection samples it, detection, evaluation.
#include "inspect_cli.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "thermomap/engine/inspect_params.h"
#include "thermomap/io/types.h"

namespace thermomap::cli {

void addInspectOptions(CLI::App* cmd, const std::shared_ptr<InspectCliOptions>& o,
                       const std::shared_ptr<ParameterRegistry>& registry) {
  cmd->add_option("RESULT_DIR", o->result_dir, "Result folder written by `thermomap-cli run` (its map.tmdb)")->required();
  cmd->add_option("--delta", o->delta_k, "Anomaly threshold in kelvin against the surface's background (default " +
                                              registry->text("inspect.delta_k") + ")");
  cmd->add_option("--min-area", o->min_area_m2,
                  "Smallest anomaly area in m2 (default " + registry->text("inspect.min_area_m2") + ")");
  cmd->add_option("--emissivity", o->emissivity, "Object emissivity applied to the camera's apparent temperatures (1 = none)")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  cmd->add_option("--reflected-temp", o->reflected_c, "Reflected apparent temperature in degrees Celsius (with --emissivity)")
      ->capture_default_str();
  cmd->add_option("--poses", o->poses,
                  "Re-pose the keyframes from this TUM trajectory (a simulated session's groundtruth.tum: "
                  "the detection with ground-truth poses)");
  cmd->add_option("--truth", o->truth, "Planted anomalies (a simulated session's anomalies_truth.yaml): print recall, "
                                       "false alarms per 100 m, centroid and area errors");
  cmd->add_option("--groundtruth", o->groundtruth,
                  "TUM trajectory the truth is in, to align the map to it (default: groundtruth.tum beside --truth)");
  cmd->add_option("--set", o->sets, "inspect parameter: name=value (repeatable; see --inspect.* options)");
  for (const auto& spec : registry->specs())
    cmd->add_option_function<std::string>(
           "--" + spec.name, [o, name = spec.name](const std::string& v) { o->sets.push_back(name + "=" + v); },
           spec.description + " (default " + registry->text(spec.name) + ")")
        ->group("Inspection parameters");
  cmd->add_option("--threads", o->threads, "Worker threads (0 = one per hardware thread)")->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "No progress");
}

Inspection runInspection(const InspectCliOptions& o, ParameterRegistry& reg, const std::string& command) {
  const bool bar = !o.quiet && ::isatty(2);
  int last = -1;
  Inspection r = thermomap::runInspection(o, reg, [&](double f) {
    const int pct = int(f * 100);
    if (!bar || pct == last) return;
    last = pct;
    std::fprintf(stderr, "\rinspecting surfaces %3d%%", pct);
    if (pct == 100) std::fprintf(stderr, "\n");
  });
  if (!r.warning.empty() && !o.quiet) std::cerr << "thermomap-cli " << command << ": " << r.warning << "\n";
  return r;
}

}  // namespace thermomap::cli
