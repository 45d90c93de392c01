#pragma once
// Loop closing over the tracker's keyframes (the paper's mapping-thread loop closing), synchronous: call
// addKeyframe() from the mapping/loop thread (see pipeline_loop_stage.h for the engine hook). Per keyframe:
// ORB on the fixed-range 8-bit image -> BoW vector -> database query (normalised score, recent keyframes
// excluded, common words, islands) -> two-way affine direct verification of the candidates -> loop edge
// into the Ceres pose graph (odometry edges from the tracking Hessians) -> optimisation -> an event with
// the keyframes that moved. The tracker itself is never touched: the live pose keeps its odometry
// continuity, and every frame's corrected pose is its keyframe's corrected pose times the frame's pose
// relative to that keyframe (correctFramePose()).
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/loop/keyframe_database.h"
#include "thermomap/loop/loop_verifier.h"
#include "thermomap/loop/pose_graph.h"
#include "thermomap/loop/thermal_orb.h"
#include "thermomap/loop/vocabulary.h"
#include "thermomap/tracking/tracker.h"

namespace thermomap {

struct LoopClosingParams {
  ThermalOrbParams orb;
  LoopQueryParams query;
  LoopVerifierParams verify;
  PoseGraphParams graph;
  // A loop must agree with the odometry within its drift bound: |predicted - measured| translation at most
  // max_correction_fraction * (path between the two keyframes) + max_correction_base_m. Repetitive places
  // (tunnels) look alike everywhere; this is what keeps a look-alike 20 m back from becoming a loop.
  double max_correction_fraction = 0.03;
  double max_correction_base_m = 1.0;
  double odometry_information_scale = 1.0;
  double loop_information_scale = 1.0;
  int max_verifications_per_keyframe = 2;
  // Place keyframes: only a keyframe that moved at least place_spacing_depth_fraction x its median depth, or
  // turned place_spacing_rad, since the last place keyframe gets ORB features, enters the BoW database and
  // queries it (every keyframe is a pose-graph node). Place recognition needs views that differ, not every
  // tracking keyframe: on campus-loop (1.5 m between keyframes, ~15 m depth) about every second one, which
  // halves the loop thread's CPU time. <= 0: every keyframe.
  double place_spacing_depth_fraction = 0.15;
  double place_spacing_rad = 0.17;
  // A verified loop is accepted once a second one verified within this many keyframes implies the same
  // drift correction (offsets within consistency_m). <= 0: every verified loop is accepted at once.
  int consistency_window_keyframes = 10;
  double consistency_m = 0.5;
  // At the end of the run (finish()), two verified loops still waiting for confirmation that share one keyframe
  // (consecutive keyframes of a revisit matched to the same old one), both within end_window_keyframes of the
  // last keyframe and consistent (offsets within consistency_m), are accepted: a revisit that starts just
  // before the session ends has no time to produce two loops with different keyframes on both ends. Each of
  // them passed the two-way check. false: pending loops are rejected at the end as before.
  bool accept_shared_at_end = true;
  int end_window_keyframes = 10;
  // A loop the graph already satisfies (its measured relative pose within these of the current estimate,
  // typically the 2nd..nth loop of one revisit after the first has corrected the drift) is added to the graph
  // without re-solving it now; the graph is solved again by the next loop that does move it, or at finish().
  // Saves a whole-graph solve per keyframe along a revisit (~50 ms each on 450 keyframes). <= 0: always solve.
  double reoptimize_min_translation_m = 0.2;
  double reoptimize_min_rotation_rad = 0.01;
};

struct LoopRecord {
  int current_id = -1, candidate_id = -1;
  std::int64_t current_stamp_ns = 0, candidate_stamp_ns = 0;
  SE3 T_cand_cur;
  Mat6 information = Mat6::Zero();  // of T_cand_cur as it entered the graph (right perturbation, [w, v])
  double cross_error = 0;
  Affine affine_cur_to_cand, affine_cand_to_cur;
  double score = 0, normalised_score = 0;
  int common_words = 0;
};

// One per accepted loop batch (moved may be empty: a loop the graph already satisfied, solved later), and one
// from finish() when its final solve moved keyframes.
struct PoseCorrectionEvent {
  int loop = -1;                                // index into loops() (the latest)
  std::vector<std::pair<int, SE3>> moved;       // keyframe id -> corrected T_world_cam (all keyframes that moved)
  double max_shift_m = 0;                       // the largest keyframe translation change
};

class LoopClosureListener {
 public:
  virtual ~LoopClosureListener() = default;
  // Called on the loop-closing thread; copy what you need.
  virtual void onPosesCorrected(const PoseCorrectionEvent&) = 0;
};

struct LoopStats {
  std::size_t keyframes = 0;
  std::size_t queries = 0;
  std::size_t place_keyframes = 0;  // keyframes with features in the database
  std::size_t detected = 0;   // candidates verified
  std::size_t accepted = 0;
  std::size_t rejected = 0;   // after finish(): detected = accepted + rejected
  std::map<std::string, std::size_t> rejected_by_reason;
  std::vector<double> keyframe_ms;  // loop-closing wall time per keyframe
  // CPU time of the loop thread per stage, summed over the run (where the loop thread's time goes).
  double features_ms = 0;  // fixed-range 8 bit + ORB
  double query_ms = 0;     // BoW transform + database query + insertion
  double verify_ms = 0;    // two-way direct alignments
  double graph_ms = 0;     // pose-graph optimisation
  std::size_t graph_solves = 0;
  double cpu_ms = 0;       // all of it (the loop thread's total CPU time)
  double medianMs() const;
};

class LoopCloser {
 public:
  LoopCloser(const RigCalibration& calibration, std::shared_ptr<const Vocabulary> vocabulary,
             const LoopClosingParams& params = {});
  ~LoopCloser();
  LoopCloser(const LoopCloser&) = delete;
  LoopCloser& operator=(const LoopCloser&) = delete;

  void addListener(LoopClosureListener* l);  // not owned; before the first keyframe

  // Processes one keyframe completely (detection, verification, correction). Keyframes in id order.
  void addKeyframe(const KeyframePtr& keyframe);
  // End of stream: loops still waiting for confirmation count as rejected.
  void finish();

  LoopStats stats() const;
  std::vector<LoopRecord> loops() const;
  std::map<int, SE3> correctedKeyframePoses() const;
  // A frame tracked against keyframe `reference_keyframe` with odometry pose T_world_cam, corrected.
  // Unknown keyframe (not processed yet): the latest keyframe's correction is applied.
  SE3 correctFramePose(int reference_keyframe, const SE3& T_world_cam) const;

  // DIR/loops.csv: one line per accepted loop.
  void writeLoopsCsv(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
