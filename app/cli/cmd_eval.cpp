// thermomap-cli eval --gt FILE --est FILE [--format tum|kitti] [--align se3|sim3|none] [--rpe-delta METERS]
// [--json] [--plot FILE.png/.svg/.pdf [--loops loops.csv]] [--pairs-from-reference]: APE and RPE with evo's
// definitions (see thermomap/engine/trajectory_eval.h).
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/io/types.h"
#include "thermomap/plot/trajectory_figure.h"

namespace thermomap::cli {
namespace {

struct EvalCliOptions {
  std::string gt, est, format = "tum", align = "se3", plot, loops;
  double rpe_delta = 100.0, max_dt = 0.01;
  bool json = false;
  bool pairs_from_reference = false;
};

int evalCommand(const EvalCliOptions& o) {
  EvalOptions eo;
  eo.format = o.format == "kitti" ? TrajectoryFormat::Kitti : TrajectoryFormat::Tum;
  eo.alignment = o.align == "none" ? TrajectoryAlignment::None
                 : o.align == "sim3" ? TrajectoryAlignment::Sim3
                                     : TrajectoryAlignment::SE3;
  eo.rpe_delta_m = o.rpe_delta;
  eo.max_dt_s = o.max_dt;
  eo.pairs_from_reference = o.pairs_from_reference;
  const PoseTrajectory gt = readTrajectory(o.gt, eo.format);
  const PoseTrajectory est = readTrajectory(o.est, eo.format);
  const EvalResult r = evaluateTrajectory(gt, est, eo);
  nlohmann::ordered_json j;
  j["pairs"] = r.pairs;
  j["alignment"] = o.align;
  j["scale"] = r.alignment.scale;
  j["path_length_m"] = r.path_length_m;
  j["ape_rmse"] = r.ape.rmse;
  j["ape_mean"] = r.ape.mean;
  j["ape_median"] = r.ape.median;
  j["ape_max"] = r.ape.max;
  j["ape_std"] = r.ape.std;
  j["ape_percent"] = r.ape_percent();
  j["rpe_delta_m"] = r.rpe_delta_m;
  j["rpe_rmse"] = r.rpe_trans.rmse;
  j["rpe_mean"] = r.rpe_trans.mean;
  j["rpe_pairs"] = r.rpe_pairs;
  j["rpe_rot_rmse_deg"] = r.rpe_rot_deg.rmse;
  j["rpe_rot_mean_deg"] = r.rpe_rot_deg.mean;
  plot::FigureOptions fo;
  if (!o.plot.empty()) {
    // The run's loops.csv beside its trajectory unless one is named (KITTI files have no time to look them up).
    std::string loops = o.loops;
    const auto beside = std::filesystem::path(o.est).parent_path() / "loops.csv";
    if (loops.empty() && eo.format == TrajectoryFormat::Tum && std::filesystem::exists(beside)) loops = beside.string();
    if (!loops.empty()) {
      if (eo.format != TrajectoryFormat::Tum) throw InputError(loops + ": loop closures need TUM trajectories (time stamps)");
      fo.loop_edges = plot::loopEdgesFromCsv(loops, est, std::max(o.max_dt, 0.01));
      j["loop_edges_drawn"] = fo.loop_edges.size();
    }
    plot::writeTrajectoryFigure(o.plot, r, fo);
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "pairs " << r.pairs << ", path " << r.path_length_m << " m, alignment " << o.align << " (scale "
              << r.alignment.scale << ")\n"
              << "APE  rmse " << r.ape.rmse << " m  mean " << r.ape.mean << "  median " << r.ape.median << "  max "
              << r.ape.max << "  (" << r.ape_percent() << " % of the path)\n"
              << "RPE  delta " << r.rpe_delta_m << " m  pairs " << r.rpe_pairs << "  rmse " << r.rpe_trans.rmse
              << " m  mean " << r.rpe_trans.mean << " m  rot mean " << r.rpe_rot_deg.mean << " deg\n";
    if (!o.plot.empty())
      std::cout << "wrote " << o.plot << (fo.loop_edges.empty() ? "" : " with " + std::to_string(fo.loop_edges.size()) + " loop closures")
                << "\n";
  }
  return kOk;
}

CommandRegistrar reg_eval(60, [](CLI::App& app) {
  auto o = std::make_shared<EvalCliOptions>();
  auto* cmd = app.add_subcommand("eval", "Compare a trajectory with ground truth: APE and RPE as evo defines them");
  cmd->add_option("--gt", o->gt, "reference trajectory")->required();
  cmd->add_option("--est", o->est, "estimated trajectory")->required();
  cmd->add_option("--format", o->format, "tum (associate by time) or kitti (by index)")
      ->check(CLI::IsMember({"tum", "kitti"}));
  cmd->add_option("--align", o->align, "Umeyama alignment: se3, sim3 (monocular peers) or none")
      ->check(CLI::IsMember({"se3", "sim3", "none"}));
  cmd->add_option("--rpe-delta", o->rpe_delta, "RPE pair spacing along the estimate's path, as evo (m)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-dt", o->max_dt, "TUM association tolerance (s)")->check(CLI::PositiveNumber);
  cmd->add_option("--plot", o->plot, "write the figure: top view in metres coloured by APE, APE and RPE against time (.png, .svg or .pdf)");
  cmd->add_option("--loops", o->loops,
                  "draw these loop closures on the plot (a run's loops.csv; default: loops.csv beside --est when present)");
  cmd->add_flag("--json", o->json, "print the figures as JSON");
  cmd->add_flag("--pairs-from-reference", o->pairs_from_reference,
                "choose the RPE pairs along the reference's path instead of the estimate's (evo's option of that name)");
  cmd->callback([o]() { guarded("eval", [&] { return evalCommand(*o); }); });
});

}  // namespace
}  // namespace thermomap::cli
