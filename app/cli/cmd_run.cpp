// thermomap-cli run SESSION --out DIR [--config FILE] [--no-loop] [--json]: the tracking pipeline over a
// recorded session folder or ROS1 bag; writes trajectory.tum (every frame), keyframes.tum, tracking.csv (per-frame log), report.json and the
// map store map.tmdb (keyframes written as they come, so an interrupted run leaves a readable store; the fused
// map points at the end), which `export` and the GUI open without re-running.
// Loop closing (core/loop, on its own thread) unless --no-loop: trajectory.tum, keyframes.tum and the store hold
// the loop-corrected poses, DIR/loops.csv lists the accepted loops, report.json gains loops_*.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "thermomap/buildinfo/resources.h"
#include "live_cli.h"
#include "thermomap/engine/parameters.h"
#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/sensor_source.h"
#include "thermomap/engine/threaded_pipeline.h"
#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/loop/pipeline_loop_stage.h"
#include "thermomap/loop/vocabulary.h"
#include "thermomap/mapping/map_store_sink.h"

namespace thermomap::cli {
namespace {

struct RunOptions {
  std::string session, out, calib, pcap, frames;  // --pcap F [--frames DIR]: a bare pcap + folder of frames
  std::vector<std::string> configs, sets;
  bool no_loop = false, json = false, quiet = false, print_config = false;
  long long max_frames = -1;
  std::string vocabulary;  // loop-closing vocabulary (empty: the default one)
  bool live = false;       // --live: a GigE camera + live Velodyne instead of a recording (live_cli.h)
  LiveCliOptions live_opts;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const std::size_t i = std::size_t(pos);
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

class Progress {
 public:
  Progress(std::size_t total, bool enabled) : total_(total), enabled_(enabled && isatty(2)) {}
  void update(std::size_t done) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total_ && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double f = total_ ? std::min(1.0, double(done) / double(total_)) : 0.0;
    const int w = 40, fill = int(f * w);
    std::cerr << "\r[" << std::string(std::size_t(fill), '#') << std::string(std::size_t(w - fill), '.') << "] "
              << done << "/" << total_ << " frames" << std::flush;
  }
  void done() {
    if (enabled_) std::cerr << "\n";
  }

 private:
  std::size_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point last_{};
};

// Frames counted as they leave the tracker (the reader runs ahead by the queue), and each frame's tracking
// statistics written to DIR/tracking.csv (docs/tracking.md, "Per-frame log"): where a run went wrong, this says
// which frames were weak, frozen, lost or re-anchored, and on what.
class FrameCounter : public PipelineListener {
 public:
  explicit FrameCounter(const std::string& csv_path) : csv_(csv_path) {
    if (!csv_) throw InputError(csv_path + ": cannot be written");
    csv_ << "index,stamp_ns,status,keyframe,new_keyframe,new_keyframe_points,new_keyframe_coherent,points,valid,valid_ratio,inlier_ratio,sigma,rms,"
            "condition,iterations,affine_a,affine_b,had_lidar,lidar_aligned,lidar_matched,lidar_only,refined,tracking_ms,"
            "joint,geo_matched,geo_sigma_m,photo_degenerate,photo_handed,photo_weakest,geo_degenerate,geo_handed,"
            "geo_weakest,held,lag_error_s,lag_error_info\n";
  }
  std::atomic<std::size_t> frames{0};
  void onFrameTracked(const FrameTrackedEvent& e) override {
    const TrackResult& r = e.result;
    char line[512];
    std::snprintf(line, sizeof(line), "%llu,%lld,%s,%d,%d,%d,%d,%d,%d,%.4f,%.4f,%.4g,%.4g,%.4g,%d,%.6f,%.4f,%d,%d,%d,%d,%d,%.3f",
                  static_cast<unsigned long long>(r.index), static_cast<long long>(r.stamp_ns), toString(r.status),
                  r.reference_keyframe, r.new_keyframe ? r.new_keyframe->id : -1,
                  r.new_keyframe ? int(r.new_keyframe->points.size()) : -1,
                  r.new_keyframe ? r.new_keyframe->coherent_points : -1, r.points, r.valid, r.valid_ratio,
                  r.inlier_ratio, r.sigma, r.rms, r.condition, r.iterations, r.affine.a, r.affine.b, int(r.had_lidar),
                  int(r.lidar_aligned), r.lidar_matched, int(r.lidar_only), int(r.refined), r.tracking_ms);
    csv_ << line;
    // Joint alignment: the directions each term did not constrain (weakest eigen-direction, camera frame).
    auto label = [&](const Vec6& dir) {
      const std::string l = r.joint ? directionLabel(dir) : std::string();
      return l.empty() ? std::string("-") : l;  // "-": no joint alignment in this frame
    };
    std::snprintf(line, sizeof(line), ",%d,%d,%.4f,%d,%d,%s,%d,%d,%s,%d,%.6g,%.6g\n", int(r.joint), r.geo_matched, r.geo_sigma,
                  int(r.photo_degenerate), r.photo_handed, label(r.photo_weakest).c_str(), int(r.geo_degenerate),
                  r.geo_handed, label(r.geo_weakest).c_str(), int(r.held), r.lag_error_s, r.lag_error_info);
    csv_ << line;
    ++frames;
  }
  void close() { csv_.close(); }

 private:
  std::ofstream csv_;
};

PoseTrajectory toTrajectory(const std::vector<PipelineSummary::StampedPose>& poses) { return stampedTrajectory(poses); }

// --vocabulary, else $THERMOMAP_VOCABULARY, else the one shipped in resources/ (the installed package's, then
// the source tree's: core/buildinfo/resources.h).
std::string vocabularyPath(const std::string& option) {
  if (!option.empty()) return option;
  if (const char* e = std::getenv("THERMOMAP_VOCABULARY"); e && *e) return e;
  const std::string name = "vocabulary/thermal_orb_k10d4.tmvoc";
  if (std::string p = findResource(name); !p.empty()) return p;
  std::string tried;
  for (const auto& d : resourceDirCandidates()) tried += (tried.empty() ? "" : ", ") + d + "/" + name;
  throw InputError("loop-closing vocabulary not found (tried " + tried +
                   "): pass --vocabulary FILE, set THERMOMAP_VOCABULARY, or run with --no-loop");
}

int runCommand(const RunOptions& o, ParameterRegistry& reg) {
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& c : o.configs) reg.loadYamlFile(c);
  for (const auto& s : o.sets) reg.setAssignment(s, "--set");
  if (o.no_loop) reg.setValue("engine.loop_closure", false);
  PipelineParams params = pipelineParamsFrom(reg);
  // Loops are closed unless --no-loop (or engine.loop_closure set false explicitly).
  params.loop_closure = !o.no_loop && (params.loop_closure || reg.isDefault("engine.loop_closure"));
  std::shared_ptr<const Vocabulary> vocabulary;
  if (params.loop_closure) vocabulary = std::make_shared<Vocabulary>(Vocabulary::load(vocabularyPath(o.vocabulary)));

  std::unique_ptr<LiveSession> live;
  std::unique_ptr<SensorSource> recorded;
  SensorSource* source = nullptr;
  if (o.live) {
    live = std::make_unique<LiveSession>(o.live_opts);
    source = &live->source();
  } else {
    recorded = o.pcap.empty() ? SensorSource::open(o.session, o.calib) : SensorSource::openPcapFrames(o.pcap, o.frames, o.calib);
    source = recorded.get();
  }
  // The source's own parameter defaults (e.g. a KITTI folder's), for what the user did not set (--set, --config).
  nlohmann::ordered_json source_defaults = nlohmann::ordered_json::object();
  for (const auto& [name, value] : source->parameterDefaults())
    if (!reg.isAssigned(name)) {
      reg.set(name, value, "source");
      source_defaults[name] = value;
    }
  if (!source_defaults.empty()) {
    const bool loops = params.loop_closure;
    params = pipelineParamsFrom(reg);
    params.loop_closure = loops;
  }
  std::filesystem::create_directories(o.out);
  // The store outlives the pipeline (Pipeline::finish() drains the sink even when the run is interrupted).
  std::map<std::string, std::string> store_params;
  for (const auto& spec : reg.specs()) store_params[spec.name] = reg.text(spec.name);
  MapStoreWriter map_writer(o.out, o.session, source->calibration(), store_params);
  MapStoreSink map_sink(map_writer);
  AsyncKeyframeSink map_async(map_sink, std::size_t(std::max(1, params.keyframe_queue_capacity)),
                              OverflowPolicy::Block);
  // Loop closing on its own thread (tracking never waits); a listener too, for each frame's reference keyframe.
  std::unique_ptr<LoopClosingStage> loop;
  std::unique_ptr<AsyncKeyframeSink> loop_async;
  if (params.loop_closure) {
    loop = std::make_unique<LoopClosingStage>(source->calibration(), vocabulary);
    loop_async = std::make_unique<AsyncKeyframeSink>(*loop, std::size_t(std::max(1, params.keyframe_queue_capacity)),
                                                     OverflowPolicy::Block);
  }
  Pipeline pipeline(source->calibration(), params);
  pipeline.addKeyframeSink(&map_async);
  FrameCounter counter((std::filesystem::path(o.out) / "tracking.csv").string());
  pipeline.addListener(&counter);
  if (loop) {
    pipeline.addKeyframeSink(loop_async.get());
    pipeline.addListener(loop.get());
  }
  Progress progress(o.max_frames > 0 ? std::min<std::size_t>(source->frameCount(), std::size_t(o.max_frames))
                                     : source->frameCount(),
                    !o.quiet && !o.json && !o.live);
  {
    ThreadedPipeline threaded(pipeline, std::size_t(params.input_queue_capacity), OverflowPolicy::Block);
    SensorItem item;
    long long frames_in = 0;
    while (source->next(item)) {
      if (item.frame) {
        if (o.max_frames > 0 && frames_in >= o.max_frames) break;
        ++frames_in;
        threaded.pushFrame(item.frame);
      } else {
        threaded.pushScan(item.scan);
      }
      progress.update(counter.frames);
    }
    if (live) live->stop();
    threaded.finish();
    progress.update(counter.frames);
    progress.done();
  }
  counter.close();
  const PipelineSummary& s = pipeline.summary();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Loop-corrected poses (each frame moves with its reference keyframe); without loops, the odometry.
  const std::vector<PipelineSummary::StampedPose> poses = loop ? loop->correctedTrajectory(s.trajectory) : s.trajectory;
  auto kfPose = [&](const Keyframe& kf) {
    return loop ? loop->closer().correctFramePose(kf.id, kf.T_world_cam) : kf.T_world_cam;
  };
  std::vector<LoopEdge> loop_edges;
  if (loop) {
    for (const auto& l : loop->closer().loops()) loop_edges.push_back({l.candidate_id, l.current_id, l.T_cand_cur, 1.0});
    loop->writeLoopsCsv((std::filesystem::path(o.out) / "loops.csv").string());
  }

  const PoseTrajectory traj = toTrajectory(poses);
  writeTrajectoryTum((std::filesystem::path(o.out) / "trajectory.tum").string(), traj);
  PoseTrajectory kfs;
  std::vector<std::pair<std::int64_t, SE3>> kf_poses;  // final keyframe poses (the store's too)
  for (const auto& kf : pipeline.tracker().keyframes()) {
    kfs.push_back({double(kf->stamp_ns) * 1e-9, kfPose(*kf)});
    kf_poses.emplace_back(kf->id, kfPose(*kf));
  }
  writeTrajectoryTum((std::filesystem::path(o.out) / "keyframes.tum").string(), kfs);
  std::vector<TimedPose> store_traj;
  for (const auto& p : poses) store_traj.push_back({p.stamp_ns, p.T_world_cam});
  const MapStoreWriter::Totals map_totals = map_writer.finish(store_traj, kf_poses, loop_edges);

  nlohmann::ordered_json rep;
  rep["session"] = o.session;
  rep["source"] = source->description();
  rep["source_notes"] = source->notes();
  rep["radiometric_camera"] = source->calibration().radiometric;
  // How long before its stamp each image was taken to show the scene (0: not compensated).
  rep["image_lag_s"] = imageLagUsedS(source->calibration(), params.tracker);
  rep["source_parameter_defaults"] = source_defaults;
  rep["frames"] = s.frames;
  rep["keyframes"] = s.keyframes;
  rep["lost_frames"] = s.lost_frames;
  rep["skipped_frozen_frames"] = s.skipped_frozen_frames;
  rep["initializing_frames"] = s.initializing_frames;
  rep["reinitializations"] = s.reinitializations;
  rep["lidar_only_frames"] = s.lidar_only_frames;
  rep["held_frames"] = s.held_frames;
  rep["frames_without_lidar"] = s.frames_without_lidar;
  rep["lidar_scans"] = s.scans;
  rep["duration_s"] = s.duration_s;
  rep["wall_s"] = wall_s;
  rep["realtime_factor"] = wall_s > 0 ? s.duration_s / wall_s : 0.0;
  rep["tracking_ms_median"] = percentile(s.tracking_ms, 0.5);
  rep["tracking_ms_p95"] = percentile(s.tracking_ms, 0.95);
  rep["tracking_wall_ms_median"] = percentile(s.tracking_wall_ms, 0.5);
  rep["tracking_wall_ms_p95"] = percentile(s.tracking_wall_ms, 0.95);
  rep["tracking_ms_clock"] = "thread CPU time";
  rep["loop_closure"] = params.loop_closure;
  {
    // Zeros with --no-loop, so the keys are always there.
    const std::vector<std::pair<std::string, double>> fields =
        loop ? loop->reportFields()
             : std::vector<std::pair<std::string, double>>{
                   {"loops_detected", 0}, {"loops_accepted", 0}, {"loops_rejected", 0}, {"loop_ms_median", 0}};
    for (const auto& [k, v] : fields) {
      if (k == "loop_ms_median") rep[k] = v;
      else rep[k] = std::size_t(v);  // counts
    }
    // Why candidates were turned down (the verifier's and the closer's own words), so a run that closes
    // nothing says what stopped it.
    nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
    if (loop)
      for (const auto& [reason, n] : loop->closer().stats().rejected_by_reason) reasons[reason] = n;
    rep["loops_rejected_by_reason"] = reasons;
  }
  rep["map_store"] = "map.tmdb";
  rep["map_keyframes"] = map_totals.keyframes;
  rep["map_points"] = map_totals.map_points;
  rep["map_points_with_temperature"] = map_totals.map_points_with_temperature;
  if (!source->calibration().radiometric) {
    // An 8-bit non-radiometric camera: the map holds intensities, not temperatures.
    rep["map_points_with_temperature"] = 0;
    rep["map_points_with_intensity"] = map_totals.map_points_with_temperature;
    rep["temperature_features"] = "off: 8-bit non-radiometric camera (the map is coloured by intensity; no "
                                  "temperatures, anomalies or temperature exports)";
  }
  const auto gt = source->groundTruth();
  if (!gt.empty()) {
    const PoseTrajectory ref = tumTrajectory(gt);
    EvalOptions eo;
    eo.alignment = TrajectoryAlignment::SE3;
    eo.rpe_delta_m = 100.0;
    eo.max_dt_s = 0.005;
    const EvalResult e = evaluateTrajectory(ref, traj, eo);
    rep["path_length_m"] = e.path_length_m;
    rep["ate_rmse_m"] = e.ape.rmse;
    rep["ate_percent"] = e.ape_percent();
    rep["ate_max_m"] = e.ape.max;
    rep["rpe_delta_m"] = e.rpe_delta_m;
    rep["rpe_pairs"] = e.rpe_pairs;
    rep["rpe_trans_percent_100m"] = e.rpe_trans_percent();
    rep["rpe_rot_deg_per_100m"] = e.rpe_rot_deg_per_100m();
  }
  nlohmann::ordered_json changed;
  for (const auto& spec : reg.specs())
    if (!reg.isDefault(spec.name)) changed[spec.name] = reg.text(spec.name);
  rep["parameters_changed"] = changed;
  if (live) {
    const LiveSourceStats ls = live->source().stats();
    rep["session"] = live->source().description();
    rep["live_frames_received"] = ls.camera.completed;
    rep["live_frames_incomplete"] = ls.camera.incomplete;
    rep["live_frames_late"] = ls.camera.late;
    rep["live_frames_dropped_by_camera_link"] = ls.camera.dropped;
    rep["live_frames_dropped_by_thermomap"] = ls.frames_dropped;
    rep["live_resent_packets"] = ls.camera.resent_packets;
    rep["live_camera_lost_events"] = ls.camera.lost_events;
    rep["live_device_clock_offset_s"] = ls.camera.device_offset_s;
    rep["live_device_clock_drift_ppm"] = ls.camera.device_drift_ppm;
    rep["live_lidar_packets"] = ls.lidar.data_packets;
    rep["live_lidar_lost_packets"] = ls.lidar.lost_packets;
    rep["live_latency_ms_median"] = percentile(ls.latency_ms, 0.5);
    rep["live_latency_ms_p95"] = percentile(ls.latency_ms, 0.95);
    const std::string rec = live->finishRecording();
    if (!rec.empty()) {
      const RecorderStats r = live->recorder()->stats();
      rep["recording"] = rec;
      rep["recording_frames_written"] = r.frames_written;
      rep["recording_frames_dropped"] = r.frames_dropped;
      rep["recording_packets_written"] = r.packets_written;
      rep["recording_packets_dropped"] = r.packets_dropped;
    }
  }
  {
    std::ofstream out(std::filesystem::path(o.out) / "report.json");
    if (!out) throw InputError(o.out + "/report.json: cannot write");
    out << rep.dump(2) << "\n";
  }
  if (o.json) {
    std::cout << rep.dump(2) << "\n";
  } else if (!o.quiet) {
    std::cout << "frames " << s.frames << ", keyframes " << s.keyframes << ", lost " << s.lost_frames << ", frozen "
              << s.skipped_frozen_frames << "; " << s.duration_s << " s of data in " << wall_s << " s (x"
              << rep["realtime_factor"].get<double>() << "); tracking median " << rep["tracking_ms_median"].get<double>()
              << " ms";
    if (rep.contains("ate_percent"))
      std::cout << "; ATE " << rep["ate_rmse_m"].get<double>() << " m = " << rep["ate_percent"].get<double>()
                << " % of " << rep["path_length_m"].get<double>() << " m";
    std::cout << "; map " << map_totals.map_points << " points (" << map_totals.map_points_with_temperature
              << " with a temperature)\nwrote " << o.out << "/{trajectory.tum,keyframes.tum,tracking.csv,report.json,map.tmdb}\n";
  }
  if (loop && !o.quiet && !o.json)
    std::cout << "loops: " << rep["loops_accepted"].get<double>() << " accepted of " << rep["loops_detected"].get<double>()
              << " candidates; wrote " << o.out << "/loops.csv\n";
  return kOk;
}

CommandRegistrar reg_run(50, [](CLI::App& app) {
  auto opts = std::make_shared<RunOptions>();
  auto registry = std::make_shared<ParameterRegistry>();
  declarePipelineParameters(*registry);
  auto* cmd = app.add_subcommand("run", "Track a recorded session (folder or ROS1 bag): trajectory, keyframes, report, map store");
  cmd->add_option("session", opts->session, "session folder or .bag file");
  cmd->add_option("--out", opts->out, "output folder");
  cmd->add_flag("--print-config", opts->print_config,
                "print every pipeline parameter as YAML (after --config/--set) and exit");
  cmd->add_option("--config", opts->configs, "pipeline parameters YAML (repeatable; later files win)");
  cmd->add_option("--set", opts->sets, "override one parameter: name=value (repeatable)");
  cmd->add_option("--calib", opts->calib, "calibration.yaml for a bag or --pcap");
  cmd->add_option("--pcap", opts->pcap, "a bare Velodyne pcap instead of SESSION, with --frames (docs/session-format.md)");
  cmd->add_option("--frames", opts->frames, "the --pcap's folder of 16-bit frames (default: found beside it)");
  cmd->add_option("--max-frames", opts->max_frames, "stop after this many thermal frames");
  cmd->add_flag("--no-loop", opts->no_loop, "run without loop closure");
  cmd->add_option("--vocabulary", opts->vocabulary,
                  "loop-closing vocabulary (.tmvoc; default resources/vocabulary/thermal_orb_k10d4.tmvoc)");
  cmd->add_flag("--json", opts->json, "print the report as JSON");
  cmd->add_flag("--quiet", opts->quiet, "no progress or summary");
  cmd->add_flag("--live", opts->live, "track live devices (--camera, --lidar, --calibration) instead of SESSION");
  addLiveDeviceOptions(cmd, opts->live_opts);
  cmd->add_option("--record", opts->live_opts.record_dir, "with --live: also record the session into this folder")
      ->group("Live devices");
  cmd->add_option("--groundtruth", opts->live_opts.groundtruth,
                  "with --live: ground-truth camera poses on the camera's device clock (a served session's groundtruth.tum)")
      ->group("Live devices");
  // One option per registered parameter, e.g. --tracking.window_size 3 (same validation as YAML).
  auto values = std::make_shared<std::vector<std::pair<std::string, std::string>>>();
  for (const auto& spec : registry->specs()) {
    auto holder = std::make_shared<std::string>();
    try {
      cmd->add_option_function<std::string>(
             "--" + spec.name, [values, name = spec.name](const std::string& v) { values->emplace_back(name, v); },
             spec.description + " (default " + registry->text(spec.name) + ")")
          ->group("Pipeline parameters");
    } catch (const CLI::Error&) {
      // A name CLI11 does not accept stays reachable through --set.
    }
  }
  cmd->callback([opts, registry, values]() {
    guarded("run", [&] {
      for (const auto& [name, v] : *values) opts->sets.push_back(name + "=" + v);
      if (opts->print_config) {
        for (const auto& c : opts->configs) registry->loadYamlFile(c);
        for (const auto& s : opts->sets) registry->setAssignment(s, "--set");
        std::cout << "# ThermoMap pipeline parameters (thermomap-cli run --print-config)\n" << registry->toYaml();
        return int(kOk);
      }
      if (opts->session.empty()) opts->session = opts->pcap;
      if (opts->live) {
        opts->live_opts.quiet = opts->quiet;
        opts->live_opts.json = opts->json;
        if (opts->session.empty()) opts->session = "live";
      }
      if (opts->session.empty() || opts->out.empty()) {
        std::cerr << "thermomap-cli run: SESSION (or --pcap F) and --out DIR are required\n";
        return int(kUsage);
      }
      return runCommand(*opts, *registry);
    });
  });
});

}  // namespace
}  // namespace thermomap::cli
