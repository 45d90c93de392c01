#include "thermomap/engine/trajectory_eval.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "thermomap/io/session.h"  // TumPose, writeTum
#include "thermomap/io/types.h"

namespace thermomap {

PoseTrajectory readTrajectory(const std::string& path, TrajectoryFormat format) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the trajectory file");
  PoseTrajectory out;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream ss(line);
    std::vector<double> v;
    for (double x; ss >> x;) v.push_back(x);
    if (!ss.eof()) throw InputError(path + ": line " + std::to_string(lineno) + ": expected numbers");
    StampedPose sp;
    if (format == TrajectoryFormat::Tum) {
      if (v.size() != 8)
        throw InputError(path + ": line " + std::to_string(lineno) + ": expected 8 values (t tx ty tz qx qy qz qw), got " +
                         std::to_string(v.size()));
      Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
      if (q.norm() < 1e-6) throw InputError(path + ": line " + std::to_string(lineno) + ": zero quaternion");
      sp.stamp_s = v[0];
      sp.pose = SE3(SO3(q), Vec3(v[1], v[2], v[3]));
    } else {
      if (v.size() != 12)
        throw InputError(path + ": line " + std::to_string(lineno) + ": expected 12 values (3x4 row-major), got " +
                         std::to_string(v.size()));
      Mat3 R;
      R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
      Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Mat3 Ro = svd.matrixU() * svd.matrixV().transpose();  // re-orthonormalised (files round to ~6 digits)
      if (Ro.determinant() < 0) throw InputError(path + ": line " + std::to_string(lineno) + ": not a rotation");
      sp.stamp_s = double(out.size());
      sp.pose = SE3(SO3(Ro), Vec3(v[3], v[7], v[11]));
    }
    out.push_back(sp);
  }
  if (out.empty()) throw InputError(path + ": no poses in the file");
  return out;
}

void writeTrajectoryTum(const std::string& path, const PoseTrajectory& t) {
  // One TUM writer in the project (core/io); this only converts the engine's pose type.
  std::vector<TumPose> poses;
  poses.reserve(t.size());
  for (const auto& p : t) {
    const auto& q = p.pose.so3().quaternion();
    const Vec3& x = p.pose.translation();
    poses.push_back(TumPose{p.stamp_s, x.x(), x.y(), x.z(), q.x(), q.y(), q.z(), q.w()});
  }
  writeTum(path, poses);
}

Sim3Transform umeyamaAlignment(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, bool with_scale) {
  Sim3Transform r;
  const std::size_t n = std::min(src.size(), dst.size());
  if (n == 0) return r;
  Vec3 ms = Vec3::Zero(), md = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ms += src[i];
    md += dst[i];
  }
  ms /= double(n);
  md /= double(n);
  Mat3 C = Mat3::Zero();
  double var_s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = src[i] - ms, b = dst[i] - md;
    C += b * a.transpose();
    var_s += a.squaredNorm();
  }
  C /= double(n);
  var_s /= double(n);
  Eigen::JacobiSVD<Mat3> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 S = Mat3::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  const Mat3 R = svd.matrixU() * S * svd.matrixV().transpose();
  const double s = with_scale && var_s > 0 ? (svd.singularValues().asDiagonal() * S).trace() / var_s : 1.0;
  r.scale = s;
  r.T = SE3(SO3(R), md - s * R * ms);
  return r;
}

std::vector<std::pair<std::size_t, std::size_t>> associateByTime(const PoseTrajectory& ref, const PoseTrajectory& est,
                                                                 double max_dt_s) {
  // evo's associate_trajectories: for each estimate stamp the nearest reference stamp within max_dt,
  // each reference used once, order kept.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::size_t j = 0;
  std::size_t last_ref = SIZE_MAX;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const double t = est[i].stamp_s;
    while (j + 1 < ref.size() && ref[j + 1].stamp_s <= t) ++j;
    std::size_t best = j;
    if (j + 1 < ref.size() && std::abs(ref[j + 1].stamp_s - t) < std::abs(ref[j].stamp_s - t)) best = j + 1;
    if (ref.empty() || std::abs(ref[best].stamp_s - t) > max_dt_s) continue;
    if (best == last_ref) continue;
    pairs.emplace_back(best, i);
    last_ref = best;
  }
  return pairs;
}

ErrorStats errorStats(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  double sum = 0, sq = 0;
  for (double x : e) {
    sum += x;
    sq += x * x;
  }
  s.mean = sum / double(e.size());
  s.rmse = std::sqrt(sq / double(e.size()));
  s.std = std::sqrt(std::max(0.0, sq / double(e.size()) - s.mean * s.mean));
  std::sort(e.begin(), e.end());
  s.min = e.front();
  s.max = e.back();
  const std::size_t m = e.size() / 2;
  s.median = e.size() % 2 ? e[m] : 0.5 * (e[m - 1] + e[m]);
  return s;
}

PoseTrajectory tumTrajectory(const std::vector<TumPose>& poses) {
  PoseTrajectory t;
  t.reserve(poses.size());
  for (const TumPose& p : poses)
    t.push_back({p.stamp_s, SE3(SO3(Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz)), Vec3(p.tx, p.ty, p.tz))});
  return t;
}

EvalResult trajectoryWithoutReference(const PoseTrajectory& est) {
  EvalResult r;
  r.pairs = est.size();
  for (std::size_t k = 0; k < est.size(); ++k) {
    r.est_positions_aligned.push_back(est[k].pose.translation());
    r.stamps_s.push_back(est[k].stamp_s);
    if (k) r.path_length_m += (est[k].pose.translation() - est[k - 1].pose.translation()).norm();
  }
  return r;
}

EvalResult evaluateTrajectory(const PoseTrajectory& ref, const PoseTrajectory& est, const EvalOptions& o) {
  EvalResult r;
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  if (o.format == TrajectoryFormat::Kitti) {
    for (std::size_t i = 0; i < std::min(ref.size(), est.size()); ++i) pairs.emplace_back(i, i);
  } else {
    pairs = associateByTime(ref, est, o.max_dt_s);
  }
  if (pairs.size() < 2)
    throw InputError("trajectories: only " + std::to_string(pairs.size()) +
                     " pose(s) associated (timestamps within " + std::to_string(o.max_dt_s) + " s)");
  r.pairs = pairs.size();
  std::vector<SE3> Q, P;
  std::vector<Vec3> qs, ps;
  for (auto [i, j] : pairs) {
    Q.push_back(ref[i].pose);
    P.push_back(est[j].pose);
    qs.push_back(ref[i].pose.translation());
    ps.push_back(est[j].pose.translation());
  }
  if (o.alignment != TrajectoryAlignment::None)
    r.alignment = umeyamaAlignment(ps, qs, o.alignment == TrajectoryAlignment::Sim3);
  // Aligned estimate poses: rotation by R, positions by the similarity.
  std::vector<SE3> Pa(P.size());
  for (std::size_t k = 0; k < P.size(); ++k)
    Pa[k] = SE3(r.alignment.T.so3() * P[k].so3(), r.alignment.apply(P[k].translation()));
  for (std::size_t k = 0; k < P.size(); ++k) {
    r.ref_positions.push_back(qs[k]);
    r.est_positions_aligned.push_back(Pa[k].translation());
    r.ape_errors.push_back((qs[k] - Pa[k].translation()).norm());
    r.stamps_s.push_back(o.format == TrajectoryFormat::Kitti ? double(k) : ref[pairs[k].first].stamp_s);
    if (k) r.path_length_m += (qs[k] - qs[k - 1]).norm();
  }
  r.ape = errorStats(r.ape_errors);

  double delta = o.rpe_delta_m;
  if (!(delta > 0) || delta > r.path_length_m) delta = r.path_length_m / 4.0;
  r.rpe_delta_m = delta;
  std::vector<std::size_t> ids;
  double acc = 0;
  // evo's default: the pairs follow the estimate's path (aligned, so a Sim(3) scale applies); optionally the
  // reference's.
  const std::vector<SE3>& path = o.pairs_from_reference ? Q : Pa;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (k) acc += (path[k].translation() - path[k - 1].translation()).norm();
    if (delta > 0 && acc >= delta) {
      ids.push_back(k);
      acc = 0;
    }
  }
  std::vector<double> et, er;
  for (std::size_t k = 0; k + 1 < ids.size(); ++k) {
    const std::size_t i = ids[k], j = ids[k + 1];
    const SE3 E = (Q[i].inverse() * Q[j]).inverse() * (Pa[i].inverse() * Pa[j]);
    et.push_back(E.translation().norm());
    er.push_back(E.so3().log().norm() * 180.0 / M_PI);
    r.rpe_stamps_s.push_back(r.stamps_s[j]);
  }
  r.rpe_errors_m = et;
  r.rpe_pairs = et.size();
  r.rpe_trans = errorStats(et);
  r.rpe_rot_deg = errorStats(er);
  return r;
}

}  // namespace thermomap
