// thermomap-cli report RESULT_DIR --out survey.pdf|survey.html [detection options as `anomalies`]
// The survey report (report/ library): summary, plan and perspective views with the anomalies numbered, a row
// per anomaly with its snapshot, the temperature histogram and the parameters.
#include <iostream>

#include "commands.h"
#include "inspect_cli.h"
#include "thermomap/engine/inspect_params.h"
#include "thermomap/mapping/writers.h"
#include "thermomap/report/survey_data.h"

namespace thermomap::cli {
namespace {

int runReport(const InspectCliOptions& o, const std::string& out, ParameterRegistry& reg) {
  const std::string ext = fileExtension(out);
  if (ext != "pdf" && ext != "html" && ext != "htm") {
    std::cerr << "thermomap-cli report: " << out << ": unknown format '." << ext << "' (expected .pdf or .html)\n";
    return kUsage;
  }
  const Inspection r = runInspection(o, reg, "report");
  report::writeSurveyReport(out, report::surveyDataFrom(r, o.result_dir));
  if (!o.quiet) std::cout << r.anomalies.size() << " anomalies -> " << out << "\n";
  return kOk;
}

const CommandRegistrar kRegisterReport(76, [](CLI::App& app) {
  auto o = std::make_shared<InspectCliOptions>();
  auto out = std::make_shared<std::string>();
  auto registry = std::make_shared<ParameterRegistry>();
  declareInspectParameters(*registry);
  auto* cmd = app.add_subcommand("report", "The survey report of a run: summary, map views, anomalies with snapshots (PDF or HTML)");
  addInspectOptions(cmd, o, registry);
  cmd->add_option("--out", *out, "Report file: .pdf or .html (images embedded)")->required();
  cmd->callback([o, out, registry] { guarded("report", [&] { return runReport(*o, *out, *registry); }); });
});

}  // namespace
}  // namespace thermomap::cli
