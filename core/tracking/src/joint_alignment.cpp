#include "thermomap/tracking/joint_alignment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include "thermomap/tracking/cell_table.h"

namespace thermomap {

namespace {

}  // namespace

void symmetricEigen6(Mat6 A, Vec6& values, Mat6& vectors) {
  Mat6 V = Mat6::Identity();
  for (int sweep = 0; sweep < 40; ++sweep) {
    double off = 0;
    for (int p = 0; p < 6; ++p)
      for (int q = p + 1; q < 6; ++q) off += A(p, q) * A(p, q);
    if (off < 1e-24 * (A.diagonal().squaredNorm() + 1e-300)) break;
    for (int p = 0; p < 6; ++p)
      for (int q = p + 1; q < 6; ++q) {
        if (std::abs(A(p, q)) < 1e-300) continue;
        const double theta = (A(q, q) - A(p, p)) / (2 * A(p, q));
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 6; ++k) {
          const double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (int k = 0; k < 6; ++k) {
          const double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
        for (int k = 0; k < 6; ++k) {
          const double vkp = V(k, p), vkq = V(k, q);
          V(k, p) = c * vkp - s * vkq;
          V(k, q) = s * vkp + c * vkq;
        }
      }
  }
  int order[6] = {0, 1, 2, 3, 4, 5};
  std::sort(order, order + 6, [&](int a, int b) { return A(a, a) < A(b, b); });
  for (int i = 0; i < 6; ++i) {
    values(i) = A(order[i], order[i]);
    vectors.col(i) = V.col(order[i]);
  }
}

namespace {

Vec6 scaleVector(double length_m) {
  Vec6 s;
  s << length_m, length_m, length_m, 1, 1, 1;
  return s;
}

std::int64_t cellKey(const Eigen::Vector3f& p, float inv) {
  const std::int64_t x = floorToInt(p.x() * inv) & 0x1FFFFF;
  const std::int64_t y = floorToInt(p.y() * inv) & 0x1FFFFF;
  const std::int64_t z = floorToInt(p.z() * inv) & 0x1FFFFF;
  return (x << 42) | (y << 21) | z;
}

}  // namespace

std::vector<Eigen::Vector3f> ringNormals(const LidarScan& scan, const CameraPoints& points, const JointParams& P,
                                         std::size_t stride) {
  std::vector<Eigen::Vector3f> normals(points.size(), Eigen::Vector3f::Zero());
  if (points.size() != scan.points.size() || points.empty()) return normals;
  int rings = 0;
  for (const auto& lp : scan.points) rings = std::max(rings, int(lp.ring) + 1);
  constexpr int kBins = 1800;  // 0.2 deg, a VLP-16's firing step at 10 Hz
  std::vector<int> table(std::size_t(rings) * kBins, -1);
  auto binOf = [](float az) {
    int b = int(std::floor(az * (kBins / 360.f)));
    return ((b % kBins) + kBins) % kBins;
  };
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& lp = scan.points[i];
    if (lp.range_m <= 0 || lp.return_index != 0) continue;
    table[std::size_t(lp.ring) * kBins + std::size_t(binOf(lp.azimuth_deg))] = int(i);
  }
  auto at = [&](int ring, int bin) {
    if (ring < 0 || ring >= rings) return -1;
    return table[std::size_t(ring) * kBins + std::size_t(((bin % kBins) + kBins) % kBins)];
  };
  stride = std::max<std::size_t>(stride, 1);
  for (std::size_t i = 0; i < scan.points.size(); i += stride) {
    const LidarPoint& lp = scan.points[i];
    if (lp.range_m <= 0 || lp.return_index != 0) continue;
    const int ring = lp.ring, b = binOf(lp.azimuth_deg);
    if (at(ring, b) != int(i)) continue;
    const Eigen::Vector3f p = points[i];
    const float range = lp.range_m;
    const float h_gap = 0.05f * range + 0.1f, v_gap = float(P.ring_max_gap_rel) * range + 0.1f;
    // Nearest neighbour within a few bins on the same ring (either side), and on the rings above and below.
    auto neighbour = [&](int r, int dir, int first, int last, float gap) -> int {
      for (int k = first; k <= last; ++k) {
        const int j = at(r, b + dir * k);
        if (j < 0 || j == int(i)) continue;
        return (points[std::size_t(j)] - p).norm() <= gap ? j : -1;
      }
      return -1;
    };
    const int hp = neighbour(ring, 1, 1, 4, h_gap), hm = neighbour(ring, -1, 1, 4, h_gap);
    int vp = neighbour(ring + 1, 1, 0, 3, v_gap), vm = neighbour(ring - 1, 1, 0, 3, v_gap);
    if (vp < 0) vp = neighbour(ring + 1, -1, 1, 3, v_gap);
    if (vm < 0) vm = neighbour(ring - 1, -1, 1, 3, v_gap);
    Eigen::Vector3f ns[4];
    int count = 0;
    auto add = [&](int h, int v) {
      if (h < 0 || v < 0) return;
      const Eigen::Vector3f n = (points[std::size_t(h)] - p).cross(points[std::size_t(v)] - p);
      const float len = n.norm();
      if (len > 1e-9f) ns[count++] = n / len;
    };
    add(hp, vp);
    add(hm, vm);
    add(hp, vm);
    add(hm, vp);
    if (count < 2) continue;
    Eigen::Vector3f sum = ns[0];
    bool agree = true;
    for (int k = 1; k < count && agree; ++k) {
      const float c = ns[0].dot(ns[k]);
      if (std::abs(c) < float(P.ring_normal_cos)) agree = false;
      sum += c < 0 ? Eigen::Vector3f(-ns[k]) : ns[k];
    }
    if (agree) normals[i] = sum.normalized();
  }
  return normals;
}

void sweepQueryPoints(const LidarScan& scan, const CameraPoints& pts, const JointParams& P, double min_range_m,
                      double max_range_m, std::vector<Eigen::Vector3d>& q, std::vector<Eigen::Vector3d>& normals) {
  // Normals only for about three times the wanted query points (most survive the planarity test).
  const std::size_t want = std::size_t(std::max(P.max_query_points, 1));
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / (3 * want));
  const std::vector<Eigen::Vector3f> nrm = ringNormals(scan, pts, P, stride);
  auto ok = [&](std::size_t i) {
    const double r = pts[i].norm();
    return nrm[i].squaredNorm() > 0 && r >= min_range_m && r <= max_range_m;
  };
  std::size_t usable = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) usable += ok(i);
  const std::size_t step = std::max<std::size_t>(1, usable / want);
  q.clear();
  normals.clear();
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!ok(i) || k++ % step != 0) continue;
    q.push_back(pts[i].cast<double>());
    normals.push_back(nrm[i].cast<double>());
  }
}

void sweepQueryPointsNearest(const CameraPoints& pts, const JointParams& P, double min_range_m, double max_range_m,
                             std::vector<Eigen::Vector3d>& q, std::vector<Eigen::Vector3d>& normals) {
  // Centroid per voxel, in the order the voxels are first seen (the sweep's firing order).
  const float inv = float(1.0 / std::max(P.query_voxel_m, 1e-3));
  CellTable slot;
  RecentCells recent;
  slot.reset(pts.size() / 4 + 16);
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  sum.reserve(pts.size() / 4 + 16);
  count.reserve(pts.size() / 4 + 16);
  for (const auto& p : pts) {
    const double r = p.norm();
    if (!(r >= min_range_m && r <= max_range_m)) continue;
    const std::int64_t key = cellKey(p, inv);
    if (const std::uint32_t* v = recent.find(key)) {  // the voxel of a point a few before
      sum[*v] += p.cast<double>();
      ++count[*v];
      continue;
    }
    auto [v, fresh] = slot.emplace(key, std::uint32_t(sum.size()));
    recent.remember(key, *v);
    if (fresh) {
      sum.push_back(p.cast<double>());
      count.push_back(1);
    } else {
      sum[*v] += p.cast<double>();
      ++count[*v];
    }
  }
  const std::size_t want = std::size_t(std::max(P.nearest_max_points, 1));
  const double step = sum.size() > want ? double(sum.size()) / double(want) : 1.0;
  q.clear();
  normals.clear();
  for (double k = 0; std::size_t(k) < sum.size(); k += step) {
    const std::size_t i = std::size_t(k);
    q.push_back(sum[i] / double(count[i]));
    normals.push_back(Eigen::Vector3d::Zero());
  }
}

GeometrySolve solveGeometry(GeometricTerm& geo, const SE3& X0, const SE3& prior_center, const Mat6& prior_info,
                            int max_iterations, double degeneracy_ratio) {
  GeometrySolve out;
  SE3 X = X0;
  Mat6 H;
  Vec6 g;
  double cost = 0;
  for (int it = 0; it < max_iterations; ++it) {
    ++out.iterations;
    geo.associate(X);
    geo.linearize(X, H, g, cost, true);
    if (geo.matched() < geo.params().min_matched) return out;
    if (degeneracy_ratio > 0) {
      // The directions the sweep does not constrain are left to the prior alone (projected out of H and g).
      const Mat6 Pj = unobservedProjector(H, std::max(geo.leverArmM(), 1.0), degeneracy_ratio, out.degenerate,
                                          out.weakest);
      H = Pj.transpose() * H * Pj;
      g = Pj.transpose() * g;
    }
    Mat6 Hd = H + prior_info;
    Vec6 gd = g + prior_info * (X * prior_center.inverse()).log();
    for (int d = 0; d < 6; ++d) Hd(d, d) += 1e-9 * (1.0 + Hd(d, d));
    const Vec6 eps = -Hd.ldlt().solve(gd);
    if (!eps.allFinite()) return out;
    X = SE3::exp(eps) * X;
    if (eps.head<3>().norm() < 1e-5 && eps.tail<3>().norm() < 1e-5) break;
  }
  geo.associate(X);
  geo.linearize(X, H, g, cost, true);
  out.ok = geo.matched() >= geo.params().min_matched && X.translation().allFinite();
  out.X = X;
  out.matched = geo.matched();
  out.sigma = geo.sigma();
  out.information = H;
  return out;
}

GeometrySolve solveGeometryCarried(GeometricTerm& geo, const SE3& X0, const SE3& prior_center, const Mat6& prior_info,
                                   int max_iterations, double degeneracy_ratio, double wide_m) {
  const double narrow = geo.params().tukey_min_m;
  SE3 X = X0;
  if (wide_m > narrow) {
    geo.setTukeyMin(wide_m);
    const GeometrySolve first = solveGeometry(geo, X0, prior_center, prior_info, max_iterations, degeneracy_ratio);
    geo.setTukeyMin(narrow);
    if (first.ok) X = first.X;
  }
  return solveGeometry(geo, X, prior_center, prior_info, max_iterations, degeneracy_ratio);
}

namespace {
// The sweeps in the frame of T_world_ref, thinned to one point per P.map_voxel_m.
CameraPoints thinnedMapPoints(const std::vector<std::pair<SE3, const CameraPoints*>>& sweeps, const SE3& T_world_ref,
                              const JointParams& P) {
  CameraPoints all;
  std::size_t total = 0;
  for (const auto& s : sweeps) total += s.second ? s.second->size() : 0;
  all.reserve(total / 2 + 16);
  const float inv = float(1.0 / std::max(P.map_voxel_m, 1e-3));
  // Kept by the thread (the map worker builds one map per keyframe): the same memory each build.
  thread_local CellSet seen;
  seen.reset(total / 2 + 16);
  const SE3 T_ref_world = T_world_ref.inverse();
  thread_local CameraPoints moved;
  thread_local std::vector<std::int64_t> keys;
  RecentCells recent;
  // Newest sweep first: where sweeps overlap, the thinned map keeps the points nearest in time.
  for (auto it = sweeps.rbegin(); it != sweeps.rend(); ++it) {
    if (!it->second) continue;
    const SE3 T = T_ref_world * it->first;
    const Eigen::Matrix3f R = T.rotation().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    const CameraPoints& pts = *it->second;
    // Moved and keyed once per point (the prefetch a few points ahead needs the key too).
    moved.resize(pts.size());
    keys.resize(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      moved[k] = R * pts[k] + t;
      keys[k] = cellKey(moved[k], inv);
    }
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (k + 8 < pts.size()) seen.prefetch(keys[k + 8]);
      if (recent.find(keys[k])) continue;  // seen a few points ago
      if (seen.insert(keys[k])) all.push_back(moved[k]);
      recent.remember(keys[k], 1);
    }
  }
  return all;
}

LidarIcpParams mapIcpParams(const LidarIcpParams& icp) {
  LidarIcpParams mp = icp;
  mp.min_range_m = 0;
  mp.max_range_m = 1e9;
  return mp;
}
}  // namespace

std::unique_ptr<LidarPlaneMap> buildLocalMap(const std::vector<std::pair<SE3, const CameraPoints*>>& sweeps,
                                             const SE3& T_world_ref, const JointParams& P,
                                             const LidarIcpParams& icp) {
  return std::make_unique<LidarPlaneMap>(thinnedMapPoints(sweeps, T_world_ref, P), mapIcpParams(icp));
}

std::shared_ptr<const LocalLidarMap> buildLocalLidarMap(
    const std::vector<std::pair<SE3, std::shared_ptr<const CameraPoints>>>& sweeps, const SE3& T_world_ref,
    const JointParams& P, const LidarIcpParams& icp, const SE3& T_cam_lidar) {
  std::vector<std::pair<SE3, const CameraPoints*>> raw;
  raw.reserve(sweeps.size());
  for (const auto& s : sweeps) raw.push_back({s.first, s.second.get()});
  const CameraPoints all = thinnedMapPoints(raw, T_world_ref, P);
  auto map = std::make_shared<LocalLidarMap>();
  // No normal computed here: each at its first query, or ahead of it by the worker after the hand-over
  // (local_map_worker.cpp; docs/tracking-speed.md, sessions 13-14). The same normals whoever computes them.
  if (P.nearest_map) map->nearest = std::make_unique<NearestPlaneMap>(all, P.nearest);
  else map->voxels = std::make_unique<LidarPlaneMap>(all, mapIcpParams(icp));
  map->T_world_map = T_world_ref;
  if (P.ring_planes && !P.nearest_map)
    map->large = extractFloorCeiling(all, T_cam_lidar.rotation() * Vec3::UnitZ(), T_cam_lidar.translation(),
                                     P.ring_plane);
  return map;
}

Mat6 unobservedProjector(const Mat6& H, double length_m, double ratio, int& degenerate, Vec6& weakest) {
  const Degeneracy d = analyseDegeneracy(H, length_m, ratio);
  const Vec6 sc = scaleVector(length_m), si = sc.cwiseInverse();
  Mat6 Q = Mat6::Identity();
  for (int i = 0; i < d.degenerate; ++i) Q -= d.eigenvectors.col(i) * d.eigenvectors.col(i).transpose();
  degenerate = d.degenerate;
  weakest = d.eigenvectors.col(0);
  return Mat6(si.asDiagonal() * Q * sc.asDiagonal());
}

Degeneracy analyseDegeneracy(const Mat6& H, double length_m, double ratio) {
  Degeneracy d;
  const Vec6 s = scaleVector(length_m).cwiseInverse();
  const Mat6 Hs = s.asDiagonal() * H * s.asDiagonal();
  symmetricEigen6(Hs, d.eigenvalues, d.eigenvectors);
  const double top = std::max(d.eigenvalues(5), 0.0);
  for (int i = 0; i < 6; ++i)
    if (!(d.eigenvalues(i) > ratio * top) || top <= 0) d.degenerate = i + 1;
  return d;
}

bool sweepLeavesADirection(const Mat6& H, double lever_arm_m, double ratio) {
  return analyseDegeneracy(H, std::max(lever_arm_m, 1.0), ratio).degenerate > 0;
}

double texturelessRatio(double ratio, double blind_ratio, bool sweep_blind) {
  return sweep_blind ? std::min(ratio, blind_ratio) : ratio;
}

DegeneracySplit splitDegenerate(const Mat6& Ha, const Mat6& Hb, double length_m, double ratio) {
  DegeneracySplit out;
  const Degeneracy da = analyseDegeneracy(Ha, length_m, ratio), db = analyseDegeneracy(Hb, length_m, ratio);
  out.weakest_a = da.eigenvectors.col(0);
  out.weakest_b = db.eigenvectors.col(0);
  out.a_degenerate = da.degenerate > 0;
  out.b_degenerate = db.degenerate > 0;
  const Vec6 sc = scaleVector(length_m), si = sc.cwiseInverse();
  const Mat6 Hbs = si.asDiagonal() * Hb * si.asDiagonal(), Has = si.asDiagonal() * Ha * si.asDiagonal();
  // Projector (scaled coordinates) removing the directions of `d` that the other term (scaled `Ho`) sees better
  // than this one does.
  auto projector = [&](const Degeneracy& d, const Mat6& Ho, double, int& handed) {
    Mat6 Q = Mat6::Identity();
    for (int i = 0; i < d.degenerate; ++i) {
      const Vec6 v = d.eigenvectors.col(i);
      if (!(v.dot(Ho * v) > std::max(d.eigenvalues(i), 0.0))) continue;  // the other sees it no better: keep both
      Q -= v * v.transpose();
      ++handed;
    }
    return Mat6(si.asDiagonal() * Q * sc.asDiagonal());  // e_s = S e: P = S^-1 Q S
  };
  out.Pa = projector(da, Hbs, std::max(db.eigenvalues(5), 0.0), out.handed_a);
  out.Pb = projector(db, Has, std::max(da.eigenvalues(5), 0.0), out.handed_b);
  return out;
}

std::string directionLabel(const Vec6& dir) {
  static const char* names[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  const double n = dir.norm();
  if (!(n > 0)) return "";
  std::string out;
  for (int k = 0; k < 6; ++k)
    if (std::abs(dir(k)) / n >= 0.5) out += (out.empty() ? "" : "+") + std::string(names[k]);
  if (out.empty()) {
    int k = 0;
    dir.cwiseAbs().maxCoeff(&k);
    out = names[k];
  }
  return out;
}

GeometricTerm::GeometricTerm(const PlaneMatcher& map, std::vector<Eigen::Vector3d> points,
                             std::vector<Eigen::Vector3d> normals, const JointParams& P,
                             const std::vector<LargePlane>* large, std::vector<int> kinds)
    : map_(map), q_(std::move(points)), qn_(std::move(normals)), P_(P), kind_(std::move(kinds)) {
  kind_.resize(q_.size(), -1);
  if (large)
    for (const LargePlane& pl : *large) large_[pl.kind == LargePlane::Ceiling ? 1 : 0] = &pl;
  c_.assign(q_.size(), Eigen::Vector3d::Zero());
  n_.assign(q_.size(), Eigen::Vector3d::Zero());
  w_.assign(q_.size(), 0.0);
}

void GeometricTerm::setInterpolation(const SE3& Y_prev, double s, std::vector<Eigen::Vector3d> points_here,
                                     std::vector<Eigen::Vector3d> normals_here) {
  if (!(s > 0) || points_here.size() != q_.size() || normals_here.size() != q_.size()) return;
  interp_s_ = s;
  Y_prev_ = Y_prev;
  q_here_ = std::move(points_here);
  qn_here_ = std::move(normals_here);
}

void GeometricTerm::clearInterpolation() {
  if (interp_s_ <= 0) return;
  interp_s_ = 0;
  q_.swap(q_here_);
  qn_.swap(qn_here_);
  q_here_.clear();
  qn_here_.clear();
}

SE3 GeometricTerm::evalPose(const SE3& X) const {
  const SE3 Y = X * offset_;
  if (interp_s_ <= 0) return Y;
  return SE3::exp(interp_s_ * (Y * Y_prev_.inverse()).log()) * Y_prev_;
}

void GeometricTerm::associate(const SE3& X) {
  const SE3 Yi = evalPose(X).inverse();
  const Eigen::Matrix3d R = Yi.rotation();
  const Eigen::Vector3d t = Yi.translation();
  std::vector<double> ar;
  ar.reserve(q_.size());
  matched_ = 0;
  plane_matched_ = 0;
  double range2 = 0;
  // The map lookups are cache misses (a local map is megabytes): started a few points ahead, they overlap.
  constexpr std::size_t kAhead0 = 12, kAhead1 = 6;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (i + kAhead0 < q_.size() && kind_[i + kAhead0] < 0) map_.prefetch(R * q_[i + kAhead0] + t, 0);
    if (i + kAhead1 < q_.size() && kind_[i + kAhead1] < 0) map_.prefetch(R * q_[i + kAhead1] + t, 1);
    const Eigen::Vector3d y = R * q_[i] + t;
    Eigen::Vector3d c, n;
    n_[i].setZero();
    w_[i] = 0;
    const int kind = kind_[i];
    if (kind >= 0) {
      // A floor / ceiling point of its own sweep: matched to the map's plane of that kind, if there is one.
      const LargePlane* pl = large_[kind];
      if (!pl || std::abs(pl->normal.dot(R * qn_[i])) < P_.min_normal_cos) continue;
      c = pl->centre;
      n = pl->normal;
    } else if (!map_.match(y, R * qn_[i], P_.min_normal_cos, c, n)) {
      continue;
    }
    const double r = n.dot(y - c);
    if (std::abs(r) > P_.max_distance_m) continue;
    c_[i] = c;
    n_[i] = n;
    ar.push_back(std::abs(r));
    range2 += q_[i].squaredNorm();
    ++matched_;
    plane_matched_ += kind >= 0;
  }
  lever_arm_m_ = matched_ > 0 ? std::sqrt(range2 / matched_) : 0.0;
  if (!ar.empty()) {
    std::nth_element(ar.begin(), ar.begin() + std::ptrdiff_t(ar.size() / 2), ar.end());
    sigma_ = std::max(1.4826 * ar[ar.size() / 2], P_.min_sigma_m);
  }
}

void GeometricTerm::linearize(const SE3& X, Mat6& H, Vec6& g, double& cost, bool reweight) {
  const SE3 Y = evalPose(X);
  const SE3 Yi = Y.inverse();
  const Eigen::Matrix3d R = Yi.rotation(), RY = Y.rotation();
  const Eigen::Vector3d t = Yi.translation();
  H.setZero();
  g.setZero();
  cost = 0;
  const double c_tukey = std::max(4.685 * sigma_, P_.tukey_min_m), inv_s2 = 1.0 / (sigma_ * sigma_);
  int used = 0;
  double acc[36] = {0}, gacc[6] = {0};
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (n_[i].squaredNorm() == 0) continue;
    const Eigen::Vector3d y = R * q_[i] + t;
    const double r = n_[i].dot(y - c_[i]);
    if (reweight) {
      const double u = r / c_tukey;
      w_[i] = std::abs(u) < 1 && std::abs(r) <= P_.max_distance_m ? (1 - u * u) * (1 - u * u) : 0.0;
    }
    const double w = w_[i];
    if (w <= 0) continue;
    // y = Y^-1 q; under Y' = exp(e) Y: dr/dw = -(q x m), dr/dv = -m, with m = R_Y n (the normal in the current frame).
    const Eigen::Vector3d m = RY * n_[i];
    const Eigen::Vector3d qm = q_[i].cross(m);
    const double J[6] = {-qm.x(), -qm.y(), -qm.z(), -m.x(), -m.y(), -m.z()};
    const double ws = w * inv_s2;
    for (int a = 0; a < 6; ++a) {
      const double wa = ws * J[a];
      for (int b = a; b < 6; ++b) acc[a * 6 + b] += wa * J[b];
      gacc[a] += wa * r;
    }
    cost += ws * r * r;
    ++used;
  }
  for (int a = 0; a < 6; ++a) {
    g(a) = gacc[a];
    for (int b = a; b < 6; ++b) H(a, b) = H(b, a) = acc[a * 6 + b];
  }
  if (interp_s_ > 0) {
    // A left perturbation e of Y moves Y_mid by about s e (one frame's motion is small).
    H *= interp_s_ * interp_s_;
    g *= interp_s_;
  }
  if (reweight) matched_ = used;
}

double GeometricTerm::cost(const SE3& X) const {
  const SE3 Yi = evalPose(X).inverse();
  const Eigen::Matrix3d R = Yi.rotation();
  const Eigen::Vector3d t = Yi.translation();
  const double inv_s2 = 1.0 / (sigma_ * sigma_);
  double cost = 0;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (w_[i] <= 0) continue;
    const double r = n_[i].dot(R * q_[i] + t - c_[i]);
    cost += w_[i] * r * r * inv_s2;
  }
  return cost;
}

}  // namespace thermomap
