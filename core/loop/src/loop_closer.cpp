#include "thermomap/loop/loop_closer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iomanip>

namespace thermomap {

double LoopStats::medianMs() const {
  if (keyframe_ms.empty()) return 0;
  auto v = keyframe_ms;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}


namespace {
// Stage times in CPU time of the loop thread (the machine may be shared: wall time would count waiting).
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  }
};
double msSince(double t0) { return Clock::now() - t0; }
}  // namespace

struct LoopCloser::Impl {
  RigCalibration calib;
  std::shared_ptr<const Vocabulary> vocab;
  LoopClosingParams P;
  LoopVerifier verifier;
  KeyframeDatabase db;
  PoseGraph graph;
  std::vector<LoopClosureListener*> listeners;
  const bool debug = std::getenv("THERMOMAP_LOOP_DEBUG") != nullptr;  // one line per verification on stderr

  struct Entry {
    KeyframePtr kf;
    BowVector bow;
    double path_m = 0;  // odometry path length from the first keyframe
  };
  std::map<int, Entry> entries;
  int last_id = -1;
  int last_place_id = -1;  // the last keyframe in the BoW database (the query's normalising neighbour)
  KeyframePtr last_place;
  struct Pending {
    KeyframePtr cur, cand;
    LoopVerification v;
    LoopCandidate c;
  };
  std::vector<Pending> pending;  // verified, waiting for a consistent second loop
  std::vector<Pending> recent;   // accepted within the consistency window
  bool graph_dirty = false;      // loop edges added since the last solve

  mutable std::mutex mutex;  // guards what other threads read: poses, stats, loops
  std::map<int, SE3> odom, corrected;
  LoopStats stats;
  std::vector<LoopRecord> loops;

  Impl(const RigCalibration& c, std::shared_ptr<const Vocabulary> v, const LoopClosingParams& p)
      : calib(c), vocab(std::move(v)), P(p), verifier(withRadiometry(p.verify, c.radiometry)) {}

  // The verifier's absolute inlier threshold is in kelvin: counts per kelvin of this rig near 20 C.
  static LoopVerifierParams withRadiometry(LoopVerifierParams v, const Radiometry& r) {
    const double c_lo = r.kelvinToCounts(283.15), c_hi = r.kelvinToCounts(303.15);
    if (std::isfinite(c_lo) && std::isfinite(c_hi) && c_hi > c_lo) v.counts_per_kelvin = (c_hi - c_lo) / 20.0;
    return v;
  }

  void process(const KeyframePtr& kf) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = Clock::now();
    Entry e;
    e.kf = kf;
    // Graph node: the previous keyframe's corrected pose times the odometry edge (keeps earlier corrections).
    SE3 init = kf->T_world_cam;
    const auto prev = entries.find(kf->previous_id);
    if (prev != entries.end()) {
      init = graph.node(prev->first) * kf->T_previous_this;
      e.path_m = prev->second.path_m + kf->T_previous_this.translation().norm();
    } else if (last_id >= 0) {
      // A new segment (re-initialisation): keep the offset the latest correction introduced.
      const SE3 corr = graph.node(last_id) * odom.at(last_id).inverse();
      init = corr * kf->T_world_cam;
      e.path_m = entries.at(last_id).path_m;
    }
    graph.setNode(kf->id, init);
    if (prev != entries.end()) {
      PoseGraphEdge edge;
      edge.from = prev->first;
      edge.to = kf->id;
      edge.T_from_to = kf->T_previous_this;
      edge.information = kf->information * P.odometry_information_scale;
      if (edge.information.isZero(0)) edge.information = Mat6::Identity() * 1e4;
      graph.addEdge(edge);
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      odom[kf->id] = kf->T_world_cam;
      corrected[kf->id] = init;
      ++stats.keyframes;
    }

    std::vector<LoopCandidate> candidates;
    if (vocab && !vocab->empty() && kf->raw && isPlace(*kf)) {
      last_place = kf;
      const auto tf = Clock::now();
      const ThermalFeatures feats = extractThermalOrb(*kf->raw, calib.radiometry, P.orb);
      const double features_ms = msSince(tf);
      const auto tq = Clock::now();
      e.bow = vocab->transform(feats.descriptors);
      const auto last = entries.find(last_place_id);
      if (last != entries.end()) {
        const LoopQueryResult q = db.query(kf->id, kf->stamp_ns, e.bow, last->second.bow, P.query);
        candidates = q.candidates;
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.queries;
      }
      db.add(kf->id, kf->stamp_ns, e.bow);
      last_place_id = kf->id;
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.place_keyframes;
      stats.features_ms += features_ms;
      stats.query_ms += msSince(tq);
    }
    entries[kf->id] = e;
    last_id = kf->id;

    int verified = 0;
    for (const auto& c : candidates) {
      if (verified >= P.max_verifications_per_keyframe) break;
      const auto ce = entries.find(c.entry);
      if (ce == entries.end()) continue;
      ++verified;
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.detected;
      }
      if (tryLoop(entries[kf->id], ce->second, c)) break;
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = msSince(c0);
    std::lock_guard<std::mutex> lock(mutex);
    stats.keyframe_ms.push_back(ms);
    stats.cpu_ms += cpu;
  }

  // Far enough (in odometry, relative to the scene depth) or turned enough since the last place keyframe?
  bool isPlace(const Keyframe& kf) const {
    if (!last_place || P.place_spacing_depth_fraction <= 0) return true;
    const SE3 rel = last_place->T_world_cam.inverse() * kf.T_world_cam;
    const double depth = kf.median_depth_m > 0 ? kf.median_depth_m : last_place->median_depth_m;
    return depth <= 0 || rel.translation().norm() >= P.place_spacing_depth_fraction * depth ||
           rel.so3().log().norm() >= P.place_spacing_rad;
  }

  bool tryLoop(const Entry& cur, const Entry& cand, const LoopCandidate& c) {
    const SE3 predicted = graph.node(cand.kf->id).inverse() * graph.node(cur.kf->id);  // T_cand_cur
    const double path = std::abs(cur.path_m - cand.path_m);
    const double bound = P.max_correction_fraction * path + P.max_correction_base_m;
    // A measured loop is at most max_translation_m long, so a prediction farther than that plus the drift
    // bound cannot pass the check below: skip the alignments (tunnels: look-alikes tens of metres back).
    if (predicted.translation().norm() > P.verify.max_translation_m + bound) {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.rejected;
      ++stats.rejected_by_reason["correction larger than the odometry drift bound"];
      return false;
    }
    std::vector<SE3> inits;
    if (predicted.translation().norm() < P.verify.max_translation_m) inits.push_back(predicted);
    inits.push_back(SE3());
    const auto tv = Clock::now();
    LoopVerification v = verifier.verify(*cur.kf, *cand.kf, inits);
    {
      std::lock_guard<std::mutex> lock(mutex);
      stats.verify_ms += msSince(tv);
    }
    if (v.accepted) {
      const double shift = (predicted.translation() - v.T_cand_cur.translation()).norm();
      if (shift > bound) {
        v.accepted = false;
        v.reason = "correction larger than the odometry drift bound";
      }
    }
    if (debug)
      std::fprintf(stderr,
                   "[loop] kf %d -> %d (%.1f s apart) eta %.2f common %d: %s | c->k valid %.2f inl %.2f a %.3f conv %d | "
                   "k->c valid %.2f inl %.2f a %.3f conv %d | cross %.4f | |t| %.2f pred %.2f path %.0f | rms %.1f %.1f sigma %.1f %.1f\n",
                   cur.kf->id, cand.kf->id, double(cur.kf->stamp_ns - cand.kf->stamp_ns) * 1e-9, c.normalised, c.common,
                   v.accepted ? "ACCEPT" : v.reason, v.cur_to_cand.valid_ratio, v.cur_to_cand.inlier_ratio,
                   v.cur_to_cand.affine.a, int(v.cur_to_cand.converged), v.cand_to_cur.valid_ratio,
                   v.cand_to_cur.inlier_ratio, v.cand_to_cur.affine.a, int(v.cand_to_cur.converged), v.cross_error,
                   v.T_cand_cur.translation().norm(), predicted.translation().norm(), std::abs(cur.path_m - cand.path_m),
                   v.cur_to_cand.rms, v.cand_to_cur.rms, v.cur_to_cand.sigma, v.cand_to_cur.sigma);
    if (!v.accepted) {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.rejected;
      ++stats.rejected_by_reason[v.reason];
      return false;
    }
    Pending p;
    p.cur = cur.kf;
    p.cand = cand.kf;
    p.v = v;
    p.c = c;
    return confirm(p);
  }

  // Where the loop says the current keyframe is, minus where the graph has it: the drift the loop corrects.
  Vec3 offset(const Pending& p) const {
    return (graph.node(p.cand->id) * p.v.T_cand_cur).translation() - graph.node(p.cur->id).translation();
  }
  // Two loops confirm each other only if they join different keyframes on both ends: consecutive keyframes
  // matched to the same old one share its mistake.
  bool consistent(const Pending& a, const Pending& b) const {
    return a.cand->id != b.cand->id && a.cur->id != b.cur->id && (offset(a) - offset(b)).norm() <= P.consistency_m;
  }

  // Temporal/geometric consistency (DBoW's "k consecutive matches", made geometric): a verified loop enters
  // the graph only when another loop verified within consistency_window_keyframes implies the same
  // correction (or one already accepted recently does). A direct alignment that locked onto a look-alike
  // place (a road 10 m further on looks much the same) implies a different drift and stays out.
  bool confirm(const Pending& p) {
    const int now = p.cur->id;
    auto expire = [&](std::vector<Pending>& v, bool count) {
      for (auto it = v.begin(); it != v.end();) {
        if (now - it->cur->id > P.consistency_window_keyframes) {
          if (count) {
            std::lock_guard<std::mutex> lock(mutex);
            ++stats.rejected;
            ++stats.rejected_by_reason["not confirmed by a consistent loop"];
          }
          it = v.erase(it);
        } else {
          ++it;
        }
      }
    };
    expire(pending, true);
    expire(recent, false);
    std::vector<Pending> batch;
    bool ok = P.consistency_m <= 0 || P.consistency_window_keyframes <= 0;
    for (const auto& r : recent)
      if (consistent(r, p)) ok = true;
    for (auto it = pending.begin(); it != pending.end();) {
      if (consistent(*it, p)) {
        batch.push_back(*it);
        it = pending.erase(it);
        ok = true;
      } else {
        ++it;
      }
    }
    if (!ok) {
      pending.push_back(p);
      return false;
    }
    batch.push_back(p);
    accept(batch);
    return true;
  }

  PoseGraphEdge loopEdge(const Pending& p) const {
    PoseGraphEdge edge;
    edge.from = p.cand->id;
    edge.to = p.cur->id;
    edge.T_from_to = p.v.T_cand_cur;
    edge.information = p.v.information * P.loop_information_scale;
    edge.loop = true;
    return edge;
  }

  void accept(const std::vector<Pending>& batch) {
    // Does the graph already agree with every loop of the batch? Then the solve is postponed.
    bool agrees = P.reoptimize_min_translation_m > 0 && P.reoptimize_min_rotation_rad > 0;
    for (const auto& p : batch) {
      const PoseGraphEdge edge = loopEdge(p);
      graph.addEdge(edge);
      const SE3 err = graph.edgeError(edge);
      if (err.translation().norm() >= P.reoptimize_min_translation_m ||
          err.so3().log().norm() >= P.reoptimize_min_rotation_rad)
        agrees = false;
    }
    PoseCorrectionEvent ev;
    double graph_ms = 0;
    if (agrees) {  // listeners still hear of the loop (nothing moved: ev.moved is empty)
      graph_dirty = true;
      recordAccepted(batch, ev, graph_ms);
      for (auto* l : listeners) l->onPosesCorrected(ev);
      return;
    }
    optimizeAndNotify(batch, ev);
  }

  // Solves the graph, records the batch's loops (may be empty: the final solve) and tells the listeners.
  void optimizeAndNotify(const std::vector<Pending>& batch, PoseCorrectionEvent& ev) {
    const std::map<int, SE3> before = graph.nodes();
    const auto tg = Clock::now();
    graph.optimize(P.graph);
    const double graph_ms = msSince(tg);
    graph_dirty = false;
    for (const auto& [id, T] : graph.nodes()) {
      const double d = (T.translation() - before.at(id).translation()).norm();
      const double r = (T.so3() * before.at(id).so3().inverse()).log().norm();
      if (d > 1e-6 || r > 1e-8) {
        ev.moved.push_back({id, T});
        ev.max_shift_m = std::max(ev.max_shift_m, d);
      }
    }
    recordAccepted(batch, ev, graph_ms);
    if (!batch.empty() || !ev.moved.empty())
      for (auto* l : listeners) l->onPosesCorrected(ev);
  }

  void recordAccepted(const std::vector<Pending>& batch, PoseCorrectionEvent& ev, double graph_ms) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& p : batch) {
        LoopRecord rec;
        rec.current_id = p.cur->id;
        rec.candidate_id = p.cand->id;
        rec.current_stamp_ns = p.cur->stamp_ns;
        rec.candidate_stamp_ns = p.cand->stamp_ns;
        rec.T_cand_cur = p.v.T_cand_cur;
        rec.information = p.v.information * P.loop_information_scale;
        rec.cross_error = p.v.cross_error;
        rec.affine_cur_to_cand = p.v.cur_to_cand.affine;
        rec.affine_cand_to_cur = p.v.cand_to_cur.affine;
        rec.score = p.c.score;
        rec.normalised_score = p.c.normalised;
        rec.common_words = p.c.common;
        ++stats.accepted;
        loops.push_back(rec);
      }
      stats.graph_ms += graph_ms;
      if (graph_ms > 0) ++stats.graph_solves;
      ev.loop = int(loops.size()) - 1;
      for (const auto& [id, T] : graph.nodes()) corrected[id] = T;
    }
    for (const auto& p : batch) recent.push_back(p);
  }

  // The end-of-run rule (LoopClosingParams::accept_shared_at_end): pending loops near the end that share one
  // keyframe and agree on the drift enter the graph together.
  void acceptSharedAtEnd() {
    if (!P.accept_shared_at_end || pending.size() < 2 || last_id < 0) return;
    std::vector<Pending> batch;
    std::vector<bool> used(pending.size(), false);
    for (std::size_t i = 0; i < pending.size(); ++i)
      for (std::size_t j = i + 1; j < pending.size(); ++j) {
        const Pending &a = pending[i], &b = pending[j];
        if (last_id - a.cur->id > P.end_window_keyframes || last_id - b.cur->id > P.end_window_keyframes) continue;
        const bool share = (a.cand->id == b.cand->id) != (a.cur->id == b.cur->id);
        if (!share || (offset(a) - offset(b)).norm() > P.consistency_m) continue;
        if (!used[i]) batch.push_back(a);
        if (!used[j]) batch.push_back(b);
        used[i] = used[j] = true;
      }
    if (batch.empty()) return;
    std::vector<Pending> rest;
    for (std::size_t i = 0; i < pending.size(); ++i)
      if (!used[i]) rest.push_back(pending[i]);
    pending = std::move(rest);
    if (debug) std::fprintf(stderr, "[loop] end of run: %zu loops sharing one keyframe accepted\n", batch.size());
    PoseCorrectionEvent ev;
    for (const auto& p : batch) graph.addEdge(loopEdge(p));
    graph_dirty = false;
    optimizeAndNotify(batch, ev);
  }

  void finish() {
    {
      const double c0 = Clock::now();
      acceptSharedAtEnd();
      const double cpu = msSince(c0);
      std::lock_guard<std::mutex> lock(mutex);
      stats.cpu_ms += cpu;
    }
    if (graph_dirty) {
      const double c0 = Clock::now();
      PoseCorrectionEvent ev;
      optimizeAndNotify({}, ev);
      const double cpu = msSince(c0);
      std::lock_guard<std::mutex> lock(mutex);
      stats.cpu_ms += cpu;
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (debug)
      std::fprintf(stderr, "[loop] %zu keyframes (%zu places), %.0f ms CPU: features %.0f, BoW+query %.0f, verification %.0f, graph %.0f (%zu solves)\n",
                   stats.keyframes, stats.place_keyframes, stats.cpu_ms, stats.features_ms, stats.query_ms, stats.verify_ms, stats.graph_ms, stats.graph_solves);
    stats.rejected += pending.size();
    if (!pending.empty()) stats.rejected_by_reason["not confirmed by a consistent loop"] += pending.size();
    pending.clear();
  }
};

LoopCloser::LoopCloser(const RigCalibration& calibration, std::shared_ptr<const Vocabulary> vocabulary,
                       const LoopClosingParams& params)
    : impl_(std::make_unique<Impl>(calibration, std::move(vocabulary), params)) {}
LoopCloser::~LoopCloser() = default;

void LoopCloser::addListener(LoopClosureListener* l) { impl_->listeners.push_back(l); }
void LoopCloser::addKeyframe(const KeyframePtr& kf) {
  if (kf) impl_->process(kf);
}
void LoopCloser::finish() { impl_->finish(); }

LoopStats LoopCloser::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}
std::vector<LoopRecord> LoopCloser::loops() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->loops;
}
std::map<int, SE3> LoopCloser::correctedKeyframePoses() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->corrected;
}

SE3 LoopCloser::correctFramePose(int ref, const SE3& T_world_cam) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const auto& d = *impl_;
  auto it = d.corrected.find(ref);
  if (it == d.corrected.end()) {
    if (d.corrected.empty()) return T_world_cam;
    it = std::prev(d.corrected.end());
  }
  return it->second * d.odom.at(it->first).inverse() * T_world_cam;
}

void LoopCloser::writeLoopsCsv(const std::string& path) const {
  std::ofstream o(path);
  if (!o) throw InputError(path + ": cannot write");
  o << "current_kf,candidate_kf,current_stamp_s,candidate_stamp_s,tx,ty,tz,qx,qy,qz,qw,cross_error,"
       "a_cur_to_cand,b_cur_to_cand,a_cand_to_cur,b_cand_to_cur,score,normalised_score,common_words\n";
  o << std::setprecision(9);
  for (const auto& l : loops()) {
    const auto q = l.T_cand_cur.so3().quaternion();
    const auto& t = l.T_cand_cur.translation();
    // Stamps exact to the nanosecond (epoch seconds do not fit a double's default 6-9 digits).
    auto stamp = [](std::int64_t ns) {
      char b[40];
      std::snprintf(b, sizeof b, "%lld.%09lld", static_cast<long long>(ns / 1000000000),
                    static_cast<long long>(ns % 1000000000));
      return std::string(b);
    };
    o << l.current_id << ',' << l.candidate_id << ',' << stamp(l.current_stamp_ns) << ','
      << stamp(l.candidate_stamp_ns) << ',' << t.x() << ',' << t.y() << ',' << t.z() << ',' << q.x() << ','
      << q.y() << ',' << q.z() << ',' << q.w() << ',' << l.cross_error << ',' << l.affine_cur_to_cand.a << ','
      << l.affine_cur_to_cand.b << ',' << l.affine_cand_to_cur.a << ',' << l.affine_cand_to_cur.b << ','
      << l.score << ',' << l.normalised_score << ',' << l.common_words << '\n';
  }
}

}  // namespace thermomap
