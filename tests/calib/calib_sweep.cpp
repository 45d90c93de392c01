// calib_sweep: accuracy of the extrinsic calibration over many simulated calibration-board recordings.
// For each seed, sim_views.h builds the board observations through the simulator's library API; then the
// calibration chain runs from the session's perturbed nominal extrinsic: closed form, refinement, joint. One CSV line per seed on
// stdout, a summary table on stderr (or --markdown FILE).
//
//   calib_sweep [--seeds N] [--first S] [--views V] [--corner-noise PX] [--range-noise M] [--markdown FILE]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sim_views.h"

using namespace thermomap;

namespace {

struct Run {
  std::uint64_t seed = 0;
  int views = 0, used = 0;
  bool ok = false, converged = false;
  double cond = 0;
  double e[3][2] = {{0, 0}, {0, 0}, {0, 0}};  // closed form, refined, joint; rot deg, trans m
  double init_rot = 0, init_trans = 0;
  std::string error;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const std::size_t i = std::size_t(std::floor(pos));
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

Run runSeed(std::uint64_t seed, int views, double corner_noise, double range_noise) {
  Run run;
  run.seed = seed;
  const test::SimBoardData d = test::simulateBoardObservations(seed, views, corner_noise, range_noise);
  const sim::SimSetup& s = d.setup;
  run.init_rot = rotationErrorDeg(s.T_cam_lidar_nominal, s.T_cam_lidar);
  run.init_trans = translationError(s.T_cam_lidar_nominal, s.T_cam_lidar);
  run.views = d.views_visible;
  run.used = int(d.obs.size());
  try {
    const ExtrinsicsReport rep = calibrateExtrinsics(d.obs, s.camera.intrinsics, d.board);
    const SE3* est[3] = {&rep.closed_form, &rep.refined, &*rep.joint};
    for (int k = 0; k < 3; ++k) {
      run.e[k][0] = rotationErrorDeg(*est[k], s.T_cam_lidar);
      run.e[k][1] = translationError(*est[k], s.T_cam_lidar);
    }
    run.cond = rep.condition;
    run.converged = rep.converged;
    run.ok = true;
  } catch (const std::exception& e) {
    run.error = e.what();
  }
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 20, views = 20;
  std::uint64_t first = 1;
  double corner_noise = 0.3, range_noise = 0.02;
  std::string markdown;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << ": missing value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seeds") seeds = std::stoi(next());
    else if (a == "--first") first = std::stoull(next());
    else if (a == "--views") views = std::stoi(next());
    else if (a == "--corner-noise") corner_noise = std::stod(next());
    else if (a == "--range-noise") range_noise = std::stod(next());
    else if (a == "--markdown") markdown = next();
    else {
      std::cerr << "usage: calib_sweep [--seeds N] [--first S] [--views V] [--corner-noise PX] [--range-noise M] "
                   "[--markdown FILE]\n";
      return 2;
    }
  }
  std::vector<Run> runs;
  std::printf("seed,views,used,ok,converged,condition,init_rot_deg,init_trans_m,cf_rot_deg,cf_trans_m,"
              "refined_rot_deg,refined_trans_m,joint_rot_deg,joint_trans_m\n");
  for (int k = 0; k < seeds; ++k) {
    const Run r = runSeed(first + std::uint64_t(k), views, corner_noise, range_noise);
    std::printf("%llu,%d,%d,%d,%d,%.3f,%.4f,%.5f,%.4f,%.5f,%.4f,%.5f,%.4f,%.5f\n", (unsigned long long)r.seed, r.views,
                r.used, int(r.ok), int(r.converged), r.cond, r.init_rot, r.init_trans, r.e[0][0], r.e[0][1], r.e[1][0],
                r.e[1][1], r.e[2][0], r.e[2][1]);
    if (!r.ok) std::fprintf(stderr, "seed %llu: %s\n", (unsigned long long)r.seed, r.error.c_str());
    std::fflush(stdout);
    runs.push_back(r);
  }
  std::ostringstream md;
  const char* names[3] = {"closed form (3 planes)", "refined (point-to-plane, Huber)", "joint (+ board poses)"};
  std::size_t ok = 0, conv = 0;
  for (const auto& r : runs) {
    ok += r.ok;
    // Converged: the solver reported convergence and the refined result lies in the truth's basin.
    conv += r.ok && r.converged && r.e[1][0] < 1.0 && r.e[1][1] < 0.05;
  }
  md << "| estimate | rot median (deg) | rot p95 (deg) | rot max (deg) | trans median (cm) | trans p95 (cm) | trans max (cm) |\n"
     << "|---|---|---|---|---|---|---|\n";
  char buf[256];
  for (int k = 0; k < 3; ++k) {
    std::vector<double> er, et;
    for (const auto& r : runs)
      if (r.ok) {
        er.push_back(r.e[k][0]);
        et.push_back(100 * r.e[k][1]);
      }
    std::snprintf(buf, sizeof buf, "| %s | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f |\n", names[k], quantile(er, 0.5),
                  quantile(er, 0.95), quantile(er, 1.0), quantile(et, 0.5), quantile(et, 0.95), quantile(et, 1.0));
    md << buf;
  }
  std::vector<double> ir, it;
  for (const auto& r : runs) {
    ir.push_back(r.init_rot);
    it.push_back(100 * r.init_trans);
  }
  std::snprintf(buf, sizeof buf,
                "\n%d seeds (%llu..%llu), %d board poses each, corner noise %.2f px, range noise %.3f m; nominal start "
                "off by %.2f deg / %.1f cm (median). Solved: %zu/%d; converged from the closed form: %zu/%d (%.1f%%).\n",
                seeds, (unsigned long long)first, (unsigned long long)(first + seeds - 1), views, corner_noise,
                range_noise, quantile(ir, 0.5), quantile(it, 0.5), ok, seeds, conv, seeds, 100.0 * conv / seeds);
  md << buf;
  std::cerr << md.str();
  if (!markdown.empty()) std::ofstream(markdown) << md.str();
  return ok == runs.size() ? 0 : 1;
}
