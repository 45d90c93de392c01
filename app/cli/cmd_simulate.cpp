// thermomap-cli simulate: writes a synthetic session (thermal frames, VLP-16 pcap, calibration, ground truth).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "commands.h"
#include "thermomap/sim/session_sim.h"

namespace thermomap::cli {
namespace {

struct SimulateArgs {
  std::string scene;
  std::string out;
  double duration_s = -1;
  std::uint64_t seed = 1;
  std::string config;
  std::string profile = "day";
  bool fast = false;
  std::string format = "session";
  bool list = false;
  bool quiet = false;
};

int runSimulate(const SimulateArgs& a) {
  if (a.list) {
    for (const auto& n : sim::builtinSceneNames()) std::cout << n << "\n";
    return kOk;
  }
  if (a.scene.empty() || a.out.empty()) {
    std::cerr << "thermomap-cli simulate: --scene and --out are required (or --list-scenes)\n";
    return kUsage;
  }
  sim::SimOptions o;
  o.scene = a.scene;
  o.duration_s = a.duration_s;
  o.seed = a.seed;
  o.profile = a.profile;
  o.fast = a.fast;
  o.format = a.format;
  if (!a.config.empty()) o.config_files.push_back(a.config);
  // Progress: a bar redrawn in place on a terminal; otherwise (a log, `make demo` under a pipe, CI) a line
  // every 10 %, with the time left, so a long simulation never looks hung.
  const bool tty = ::isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  int last_decile = 0;
  if (!a.quiet)
    o.progress = [tty, t0, &last_decile](double f) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double left = f > 0.02 ? el * (1.0 - f) / f : -1.0;
      char eta[48] = "";
      if (left >= 0) std::snprintf(eta, sizeof eta, ", about %.0f s left", left);
      if (tty) {
        const int n = int(f * 30.0 + 0.5);
        std::fprintf(stderr, "\rsimulating [%-30s] %5.1f%%%s   ", std::string(std::size_t(std::clamp(n, 0, 30)), '#').c_str(),
                     100.0 * f, eta);
      } else if (int(f * 10.0) > last_decile) {
        last_decile = int(f * 10.0);
        std::fprintf(stderr, "simulating: %d %% after %.0f s%s\n", last_decile * 10, el, eta);
      }
      std::fflush(stderr);
    };
  const sim::SimResult r = sim::simulateSession(o, a.out);
  if (tty && !a.quiet) std::fprintf(stderr, "\n");
  if (a.format == "kitti") {
    std::cout << "wrote " << r.output << " (KITTI odometry layout, sequence 00): " << r.frames << " frames, "
              << r.lidar_points << " points (" << (r.frames ? r.lidar_points / r.frames : 0) << " a sweep), "
              << r.duration_s << " s, path " << r.path_length_m << " m, in " << r.wall_s << " s\n";
    return kOk;
  }
  std::cout << "wrote " << r.output << ": " << r.frames << " thermal frames (" << r.frozen_frames << " frozen by NUC), "
            << r.lidar_packets << " LiDAR packets, " << r.lidar_points << " points, " << r.duration_s << " s, path "
            << r.path_length_m << " m, in " << r.wall_s << " s\n";
  return kOk;
}

const CommandRegistrar reg(30, [](CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* c = app.add_subcommand("simulate", "Write a synthetic session (thermal camera + VLP-16) with ground truth");
  c->add_option("--scene", args->scene, "Built-in scene name (see --list-scenes) or a scene .yaml file");
  c->add_option("--out", args->out, "Output session folder (or .bag file with --format bag, KITTI root with --format kitti)");
  c->add_option("--duration", args->duration_s, "Seconds to simulate (default: the scene's)")->check(CLI::PositiveNumber);
  c->add_option("--seed", args->seed, "Random seed (same seed and options: identical bytes)");
  c->add_option("--config", args->config, "YAML merged over the scene (any scene, camera, lidar, rig key)")
      ->check(CLI::ExistingFile);
  c->add_option("--profile", args->profile, "day or night")->check(CLI::IsMember({"day", "night"}));
  c->add_flag("--fast", args->fast, "320x256, one sample per pixel, 5 s unless --duration (for tests)");
  c->add_option("--format", args->format,
                 "session (folder, format v1), bag (ROS1) or kitti (odometry layout: HDL-64-like LiDAR, 8-bit camera "
                 "1226x370 or 613x185 with --fast, 10 Hz)")
      ->check(CLI::IsMember({"session", "bag", "kitti"}));
  c->add_flag("--list-scenes", args->list, "List the built-in scenes and exit");
  c->add_flag("--quiet", args->quiet, "No progress bar");
  c->callback([args]() { guarded("simulate", [args]() { return runSimulate(*args); }); });
});

}  // namespace
}  // namespace thermomap::cli
