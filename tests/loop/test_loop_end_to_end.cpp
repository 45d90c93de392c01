// End to end through the engine: Pipeline (real Tracker) -> AsyncKeyframeSink -> LoopClosingStage, on frames
// and LiDAR sweeps rendered from a textured wall. A path that comes back to its start closes a loop whose
// relative pose matches the truth; a path along a wall whose texture repeats every 2 m (a tunnel-like
// look-alike place every period) and never comes back accepts none.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "synthetic_room.h"
#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/threaded_pipeline.h"
#include "thermomap/loop/pipeline_loop_stage.h"

using namespace thermomap;

namespace {

// The plane z = wall_z (world; camera x right, y down, z forward) with a temperature texture baked at 1 cm.
struct Wall {
  double wall_z = 3.0, x0 = -4, x1 = 14, y0 = -3, y1 = 3, res = 0.01;
  double period_m = 0;  // > 0: the texture repeats along x
  int nx = 0, ny = 0;
  std::vector<float> tex;

  Wall(std::uint64_t seed, double period) : period_m(period) {
    nx = int((x1 - x0) / res);
    ny = int((y1 - y0) / res);
    tex.assign(std::size_t(nx) * ny, 7300.f);  // 19 C at 0.04 K/count
    std::mt19937 rng{static_cast<unsigned>(seed)};
    const double span = period > 0 ? period : x1 - x0;
    std::uniform_real_distribution<double> ux(0, span), uy(y0, y1), ur(0.04, 0.25), ud(-120, 120);
    const int blobs = int(40 * span);
    for (int b = 0; b < blobs; ++b) {
      const double bx = ux(rng), by = uy(rng), r = ur(rng), d = ud(rng);
      const bool square = b % 3 == 0;
      for (double rep = period > 0 ? x0 - span : x0; rep < x1 + span; rep += span) {
        const double cx = (period > 0 ? rep : x0) + bx;
        for (int iy = std::max(0, int((by - r - y0) / res)); iy < std::min(ny, int((by + r - y0) / res) + 1); ++iy)
          for (int ix = std::max(0, int((cx - r - x0) / res)); ix < std::min(nx, int((cx + r - x0) / res) + 1); ++ix) {
            const double px = x0 + ix * res - cx, py = y0 + iy * res - by;
            const double q = square ? std::max(std::abs(px), std::abs(py)) / r : std::hypot(px, py) / r;
            if (q < 1) tex[std::size_t(iy) * nx + ix] += float(d * (q < 0.8 ? 1.0 : (1 - q) / 0.2));
          }
        if (period <= 0) break;
      }
    }
  }
  double at(double x, double y) const {
    const double fx = (x - x0) / res, fy = (y - y0) / res;
    const int ix = std::clamp(int(fx), 0, nx - 2), iy = std::clamp(int(fy), 0, ny - 2);
    const double ax = std::clamp(fx - ix, 0.0, 1.0), ay = std::clamp(fy - iy, 0.0, 1.0);
    const auto T = [&](int i, int j) { return double(tex[std::size_t(j) * nx + i]); };
    return (1 - ay) * ((1 - ax) * T(ix, iy) + ax * T(ix + 1, iy)) + ay * ((1 - ax) * T(ix, iy + 1) + ax * T(ix + 1, iy + 1));
  }
  // Ray from camera centre o along d (world) to the wall.
  bool hit(const Vec3& o, const Vec3& d, Vec3& p) const {
    if (d.z() <= 1e-6) return false;
    p = o + (wall_z - o.z()) / d.z() * d;
    return true;
  }
  ThermalFrame render(const PinholeRadTan& cam, const SE3& T_wc, std::int64_t ns, std::uint64_t idx, std::mt19937& rng) const {
    ThermalFrame f;
    f.width = cam.width;
    f.height = cam.height;
    f.stamp_ns = ns;
    f.index = idx;
    f.counts.resize(std::size_t(cam.width) * cam.height);
    std::normal_distribution<double> noise(0, 1.0);
    const Mat3 R = T_wc.rotation();
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        Vec3 p;
        const Vec3 d = R * cam.unproject(Eigen::Vector2d(x, y));
        const double v = hit(T_wc.translation(), d, p) ? at(p.x(), p.y()) : 7000.0;
        f.counts[std::size_t(y) * cam.width + x] = std::uint16_t(std::lround(v + noise(rng)));
      }
    return f;
  }
  LidarScan scan(const PinholeRadTan& cam, const SE3& T_wc, std::int64_t ns) const {
    LidarScan s;
    s.stamp_ns = s.end_stamp_ns = ns;
    const Mat3 R = T_wc.rotation();
    for (int y = 0; y < cam.height; y += 3)
      for (int x = 0; x < cam.width; x += 3) {
        Vec3 p;
        if (!hit(T_wc.translation(), R * cam.unproject(Eigen::Vector2d(x + 0.4, y + 0.6)), p)) continue;
        const Vec3 pc = T_wc.inverse() * p;
        LidarPoint lp;
        lp.x = float(pc.x());
        lp.y = float(pc.y());
        lp.z = float(pc.z());
        lp.range_m = float(pc.norm());
        lp.stamp_ns = ns;
        s.points.push_back(lp);
      }
    return s;
  }
};

PinholeRadTan smallCamera() { return thermomap::testing::smallTestCamera(); }

using PathFn = SE3 (*)(double);

SE3 backAndForth(double t) {  // out 6 m and back along the wall, back at the start at t = 14 s
  const double x = 3.0 - 3.0 * std::cos(2 * M_PI * t / 14.0);
  return SE3(SO3::fromRPY(0.02 * std::sin(t), 0.03 * std::sin(0.7 * t), 0.0), Vec3(x, 0.1 * std::sin(0.5 * t), 0.0));
}
SE3 straightOn(double t) { return SE3(SO3::fromRPY(0.0, 0.02 * std::sin(0.6 * t), 0.0), Vec3(0.8 * t, 0.0, 0.0)); }

std::shared_ptr<Vocabulary> trainVocabulary(const PinholeRadTan& cam, const Radiometry& r) {
  // Trained on another wall (other seed): the test does not learn the words of the place it recognises.
  const Wall other(99, 0);
  std::mt19937 rng(5);
  std::vector<std::vector<BinaryDescriptor>> docs;
  for (int i = 0; i < 30; ++i) {
    const ThermalFrame f = other.render(cam, SE3(SO3(), Vec3(-2.0 + 0.5 * i, 0.2 * std::sin(i), 0)), 0, 0, rng);
    docs.push_back(extractThermalOrb(f, r).descriptors);
  }
  VocabularyParams p;
  p.branching = 8;
  p.depth = 3;
  return std::make_shared<Vocabulary>(Vocabulary::train(docs, p));
}

// What a listener (the GUI) learns from the events: the latest pose of every keyframe that moved.
struct EventLog : LoopClosureListener {
  std::size_t events = 0;
  std::map<int, SE3> moved;
  void onPosesCorrected(const PoseCorrectionEvent& e) override {
    ++events;
    for (const auto& [id, T] : e.moved) moved[id] = T;
  }
};

struct Outcome {
  LoopStats stats;
  std::vector<LoopRecord> loops;
  std::map<int, SE3> truth_kf;  // keyframe id -> true pose
  std::map<int, SE3> corrected_kf;  // keyframe id -> final (loop-corrected) pose
  EventLog log;
  double max_err_before = 0, max_err_after = 0;
  std::size_t lost = 0;
};

Outcome runPath(const Wall& wall, PathFn path, double duration_s) {
  const PinholeRadTan cam = smallCamera();
  RigCalibration calib;
  calib.camera = cam;
  calib.camera_time_constant_s = 0;  // the synthetic renderer has no bolometer lag
  PipelineParams pp;
  pp.tracker.depth.grid_cell_px = 8;
  Pipeline pipeline(calib, pp);
  LoopClosingParams lp;
  lp.query.exclude_recent_keyframes = 6;
  lp.query.exclude_recent_s = 5.0;
  LoopClosingStage stage(calib, trainVocabulary(cam, calib.radiometry), lp);
  Outcome o;
  stage.closer().addListener(&o.log);
  AsyncKeyframeSink async(stage, 16, OverflowPolicy::Block);
  pipeline.addKeyframeSink(&async);
  pipeline.addListener(&stage);
  std::mt19937 rng(1);
  const int n = int(duration_s * 30);
  std::map<std::int64_t, SE3> truth;
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    const std::int64_t ns = std::int64_t(std::llround(t * 1e9));
    truth[ns] = path(t);
    if (i % 3 == 0) pipeline.pushScan(std::make_shared<LidarScan>(wall.scan(cam, path(t), ns)));
    pipeline.pushFrame(std::make_shared<ThermalFrame>(wall.render(cam, path(t), ns, std::uint64_t(i), rng)));
  }
  pipeline.finish();
  o.stats = stage.closer().stats();
  o.loops = stage.closer().loops();
  o.corrected_kf = stage.closer().correctedKeyframePoses();
  o.lost = pipeline.summary().lost_frames;
  for (const auto& kf : pipeline.summary().keyframes_list) o.truth_kf[kf->id] = truth.at(kf->stamp_ns);
  // Errors relative to the first pose (the tracker starts at identity = truth(0)).
  const SE3 T0 = path(0);
  const auto corrected = stage.correctedTrajectory(pipeline.summary().trajectory);
  for (std::size_t i = 0; i < corrected.size(); ++i) {
    const SE3 gt = T0.inverse() * truth.at(corrected[i].stamp_ns);
    o.max_err_before = std::max(o.max_err_before, (pipeline.summary().trajectory[i].T_world_cam.translation() - gt.translation()).norm());
    o.max_err_after = std::max(o.max_err_after, (corrected[i].T_world_cam.translation() - gt.translation()).norm());
  }
  std::cout << "[loop] keyframes " << o.stats.keyframes << ", queries " << o.stats.queries << ", detected "
            << o.stats.detected << ", accepted " << o.stats.accepted << ", rejected " << o.stats.rejected
            << "; max error " << o.max_err_before << " m before, " << o.max_err_after << " m after\n";
  return o;
}

}  // namespace

TEST(LoopEndToEnd, RevisitClosesWithTheTrueRelativePose) {
  const Wall wall(7, 0);
  const Outcome o = runPath(wall, backAndForth, 15.5);
  EXPECT_EQ(o.lost, 0u);
  EXPECT_GT(o.stats.queries, 10u);
  ASSERT_GE(o.stats.accepted, 1u) << "detected " << o.stats.detected << ", rejected " << o.stats.rejected;
  for (const auto& l : o.loops) {
    // A loop spans the return: candidate from the way out, current near the end.
    EXPECT_GT(double(l.current_stamp_ns - l.candidate_stamp_ns) * 1e-9, 5.0);
    const SE3 truth = o.truth_kf.at(l.candidate_id).inverse() * o.truth_kf.at(l.current_id);
    EXPECT_LT((truth.inverse() * l.T_cand_cur).translation().norm(), 0.03);
    EXPECT_LT(l.cross_error, 0.05);
    EXPECT_NEAR(l.affine_cur_to_cand.a, 1.0, 0.1);
  }
  // Loops the graph already satisfied were added without a solve (at most one solve per accepted loop); the
  // final poses still satisfy every accepted loop (finish() solves what was postponed).
  // Place keyframes: not every tracking keyframe enters the BoW database, but enough to find the revisit.
  EXPECT_LT(o.stats.place_keyframes, o.stats.keyframes);
  EXPECT_GT(4 * o.stats.place_keyframes, o.stats.keyframes);
  EXPECT_GE(o.stats.graph_solves, 1u);
  EXPECT_LE(o.stats.graph_solves, o.stats.accepted);
  for (const auto& l : o.loops) {
    const SE3 graph_rel = o.corrected_kf.at(l.candidate_id).inverse() * o.corrected_kf.at(l.current_id);
    EXPECT_LT((l.T_cand_cur.inverse() * graph_rel).translation().norm(), 0.03) << l.current_id << " -> " << l.candidate_id;
  }
  // A listener that applies the events ends with the final poses (postponed solves included).
  EXPECT_GE(o.log.events, 1u);
  ASSERT_FALSE(o.log.moved.empty());
  for (const auto& [id, T] : o.log.moved)
    EXPECT_LT((T.inverse() * o.corrected_kf.at(id)).log().norm(), 1e-9) << "keyframe " << id;
  // The correction does not damage an already good trajectory.
  EXPECT_LT(o.max_err_after, std::max(0.05, 1.5 * o.max_err_before));
}

TEST(LoopEndToEnd, RepetitiveWallWithoutRevisitAcceptsNoLoop) {
  const Wall wall(11, 2.0);
  const Outcome o = runPath(wall, straightOn, 15.0);
  EXPECT_EQ(o.lost, 0u);
  EXPECT_GT(o.stats.queries, 10u);
  // The look-alikes are found (the place recognition does its job) but none is accepted as a loop.
  EXPECT_GT(o.stats.detected, 0u);
  EXPECT_EQ(o.stats.accepted, 0u);
  EXPECT_TRUE(o.loops.empty());
}
