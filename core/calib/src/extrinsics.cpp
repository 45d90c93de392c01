// Extrinsics from board planes: selection, closed form, Ceres refinement (point-to-plane and joint),
// quality report. Ceres stays inside this file.
#include "thermomap/calib/extrinsics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>

#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/rotation.h>

namespace thermomap {

double normalsCondition(const std::vector<Vec3>& normals) {
  if (normals.size() < 3) return std::numeric_limits<double>::infinity();
  Eigen::MatrixXd N(normals.size(), 3);
  for (std::size_t i = 0; i < normals.size(); ++i) N.row(Eigen::Index(i)) = normals[i].transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(N);
  const Vec3 s = svd.singularValues();
  if (s[2] <= 1e-12 * s[0]) return std::numeric_limits<double>::infinity();
  return s[0] / s[2];
}

double rotationErrorDeg(const SE3& a, const SE3& b) {
  const Eigen::AngleAxisd aa(a.rotation() * b.rotation().transpose());
  return std::abs(aa.angle()) * 180.0 / M_PI;
}

double translationError(const SE3& a, const SE3& b) { return (a.translation() - b.translation()).norm(); }

std::array<std::size_t, 3> selectThreePlanes(const std::vector<Vec3>& n) {
  if (n.size() < 3) throw CalibrationError("plane selection needs at least 3 planes, got " + std::to_string(n.size()));
  double best = std::numeric_limits<double>::infinity();
  std::array<std::size_t, 3> sel{0, 1, 2};
  for (std::size_t a = 0; a < n.size(); ++a)
    for (std::size_t b = a + 1; b < n.size(); ++b) {
      const double ab = n[a].dot(n[b]);
      for (std::size_t c = b + 1; c < n.size(); ++c) {
        // -log p up to a constant: the three normals as different as possible.
        const double e = ab + n[b].dot(n[c]) + n[c].dot(n[a]);
        if (e < best) {
          best = e;
          sel = {a, b, c};
        }
      }
    }
  return sel;
}

SE3 closedFormExtrinsic(const std::vector<PlaneObservation>& obs, const std::vector<std::size_t>& use) {
  if (use.size() < 3) throw CalibrationError("closed form needs 3 plane pairs, got " + std::to_string(use.size()));
  // Rotation: maximise sum n_c . R n_v.  H = sum n_v n_c^T = U S V^T, R = V diag(1, 1, det) U^T.
  Mat3 H = Mat3::Zero();
  std::vector<Vec3> nc;
  for (auto i : use) {
    H += obs[i].lidar_plane.normal * obs[i].cam_plane.normal.transpose();
    nc.push_back(obs[i].cam_plane.normal);
  }
  if (normalsCondition(nc) > 1e4)
    throw CalibrationError("closed form: the selected board normals do not span 3D (boards nearly parallel or all "
                           "tilted about one axis); record views tilted left/right and up/down");
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  // Translation: a LiDAR plane (n_v, d_v) maps to the camera as n_c = R n_v, d_c = d_v - n_c . t.
  Eigen::MatrixXd A(use.size(), 3);
  Eigen::VectorXd b(use.size());
  for (std::size_t k = 0; k < use.size(); ++k) {
    const auto& o = obs[use[k]];
    A.row(Eigen::Index(k)) = o.cam_plane.normal.transpose();
    b[Eigen::Index(k)] = o.lidar_plane.d - o.cam_plane.d;
  }
  const Vec3 t = A.colPivHouseholderQr().solve(b);
  return SE3(SO3(R), t);
}

namespace {

// T = [Exp(w) R0, t0 + v]; residual n_c . (T p) + d_c, in sigmas.
struct PointToPlaneCost {
  PointToPlaneCost(const Vec3& R0p, const Vec3& t0, const Plane& pl, double inv_sigma)
      : q(R0p), t0(t0), n(pl.normal), d(pl.d), w(inv_sigma) {}
  template <typename T>
  bool operator()(const T* const x, T* r) const {
    T qq[3] = {T(q.x()), T(q.y()), T(q.z())}, rq[3];
    ceres::AngleAxisRotatePoint(x, qq, rq);
    T s = T(d);
    for (int k = 0; k < 3; ++k) s += T(n[k]) * (rq[k] + T(t0[k]) + x[3 + k]);
    r[0] = s * T(w);
    return true;
  }
  Vec3 q, t0, n;
  double d, w;
};

// Joint: LiDAR point against the board's own z = 0 plane, board pose B = [Exp(wb) RB0, tB0 + vb].
struct PointToBoardCost {
  PointToBoardCost(const Vec3& R0p, const Vec3& t0, const Vec3& nb0, const Vec3& tb0, double inv_sigma)
      : q(R0p), t0(t0), nb0(nb0), tb0(tb0), w(inv_sigma) {}
  template <typename T>
  bool operator()(const T* const x, const T* const b, T* r) const {
    T qq[3] = {T(q.x()), T(q.y()), T(q.z())}, rq[3];
    ceres::AngleAxisRotatePoint(x, qq, rq);
    T n0[3] = {T(nb0.x()), T(nb0.y()), T(nb0.z())}, n[3];
    ceres::AngleAxisRotatePoint(b, n0, n);
    T s = T(0);
    for (int k = 0; k < 3; ++k) s += n[k] * (rq[k] + T(t0[k]) + x[3 + k] - T(tb0[k]) - b[3 + k]);
    r[0] = s * T(w);
    return true;
  }
  Vec3 q, t0, nb0, tb0;
  double w;
};

template <typename T>
void projectRadTan(const PinholeRadTan& c, const T* P, T* uv) {
  const T x = P[0] / P[2], y = P[1] / P[2];
  const T r2 = x * x + y * y;
  const T radial = T(1) + T(c.k1) * r2 + T(c.k2) * r2 * r2 + T(c.k3) * r2 * r2 * r2;
  const T xd = x * radial + T(2 * c.p1) * x * y + T(c.p2) * (r2 + T(2) * x * x);
  const T yd = y * radial + T(c.p1) * (r2 + T(2) * y * y) + T(2 * c.p2) * x * y;
  uv[0] = T(c.fx) * xd + T(c.cx);
  uv[1] = T(c.fy) * yd + T(c.cy);
}

struct CornerCost {
  CornerCost(const Vec3& RB0X, const Vec3& tb0, const Eigen::Vector2d& uv, const PinholeRadTan& cam, double inv_sigma)
      : q(RB0X), tb0(tb0), uv(uv), cam(cam), w(inv_sigma) {}
  template <typename T>
  bool operator()(const T* const b, T* r) const {
    T qq[3] = {T(q.x()), T(q.y()), T(q.z())}, P[3];
    ceres::AngleAxisRotatePoint(b, qq, P);
    for (int k = 0; k < 3; ++k) P[k] += T(tb0[k]) + b[3 + k];
    T p[2];
    projectRadTan(cam, P, p);
    r[0] = (p[0] - T(uv.x())) * T(w);
    r[1] = (p[1] - T(uv.y())) * T(w);
    return true;
  }
  Vec3 q, tb0;
  Eigen::Vector2d uv;
  PinholeRadTan cam;
  double w;
};

SE3 applyDelta(const SE3& T0, const double* x) {
  const Vec3 w(x[0], x[1], x[2]);
  const double ang = w.norm();
  const Mat3 dR = ang > 1e-15 ? Eigen::AngleAxisd(ang, w / ang).toRotationMatrix() : Mat3::Identity();
  return SE3(SO3(Mat3(dR * T0.rotation())), T0.translation() + Vec3(x[3], x[4], x[5]));
}

double pooledPlaneSigma(const std::vector<PlaneObservation>& obs, const std::vector<std::size_t>& use) {
  double s = 0, dof = 0;
  for (auto i : use) {
    const auto& o = obs[i];
    s += o.plane_fit_rms_m * o.plane_fit_rms_m * double(o.lidar_points.size());
    dof += double(o.lidar_points.size()) - 3.0;
  }
  return dof > 0 ? std::max(1e-4, std::sqrt(s / dof)) : 0.02;
}

double pooledCornerSigma(const std::vector<PlaneObservation>& obs, const std::vector<std::size_t>& use,
                         const PinholeRadTan& cam, const BoardSpec& board) {
  const auto X = board.objectPoints();
  double s = 0, dof = 0;
  for (auto i : use) {
    const auto& o = obs[i];
    if (o.corners.size() != X.size()) continue;
    for (std::size_t j = 0; j < X.size(); ++j) {
      const auto uv = cam.project(o.T_cam_board * X[j]);
      if (!uv) continue;
      s += (*uv - o.corners[j]).squaredNorm();
      dof += 2.0;
    }
    dof -= 6.0;
  }
  return dof > 0 ? std::max(0.02, std::sqrt(s / dof)) : 0.3;
}

}  // namespace

RefineResult refineExtrinsic(const std::vector<PlaneObservation>& obs, const std::vector<std::size_t>& use,
                             const SE3& initial, const PinholeRadTan& camera, const BoardSpec& board,
                             const RefineOptions& opt) {
  const double sigma_r = opt.range_sigma_m > 0 ? opt.range_sigma_m : pooledPlaneSigma(obs, use);
  const double sigma_px = opt.corner_sigma_px > 0 ? opt.corner_sigma_px : pooledCornerSigma(obs, use, camera, board);
  const auto X = board.objectPoints();

  RefineResult res;
  // Anchored parameterisation: the residuals are built around an anchor pose and the solver moves a
  // small delta. Building it a second time around the solution gives the covariance at the solution.
  ceres::HuberLoss huber(opt.huber_sigmas);
  ceres::LossFunction* loss = &huber;
  auto build = [&](ceres::Problem& problem, const SE3& anchor, const std::vector<SE3>& board_anchor, double* x,
                   std::vector<std::array<double, 6>>& bx) {
    problem.AddParameterBlock(x, 6);
    bx.assign(use.size(), {0, 0, 0, 0, 0, 0});
    for (std::size_t k = 0; k < use.size(); ++k) {
      const auto& o = obs[use[k]];
      if (opt.joint) {
        const SE3& B0 = board_anchor[k];
        const Vec3 nb0 = B0.rotation().col(2);
        for (const auto& p : o.lidar_points) {
          auto* cost = new ceres::AutoDiffCostFunction<PointToBoardCost, 1, 6, 6>(
              new PointToBoardCost(anchor.rotation() * p, anchor.translation(), nb0, B0.translation(), 1.0 / sigma_r));
          problem.AddResidualBlock(cost, loss, x, bx[k].data());
        }
        if (o.corners.size() == X.size()) {
          for (std::size_t j = 0; j < X.size(); ++j) {
            auto* cost = new ceres::AutoDiffCostFunction<CornerCost, 2, 6>(
                new CornerCost(B0.rotation() * X[j], B0.translation(), o.corners[j], camera, 1.0 / sigma_px));
            problem.AddResidualBlock(cost, nullptr, bx[k].data());
          }
        }
      } else {
        for (const auto& p : o.lidar_points) {
          auto* cost = new ceres::AutoDiffCostFunction<PointToPlaneCost, 1, 6>(
              new PointToPlaneCost(anchor.rotation() * p, anchor.translation(), o.cam_plane, 1.0 / sigma_r));
          problem.AddResidualBlock(cost, loss, x);
        }
      }
    }
  };

  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  std::vector<SE3> boards0;
  for (auto i : use) boards0.push_back(obs[i].T_cam_board);

  double x[6] = {0, 0, 0, 0, 0, 0};
  std::vector<std::array<double, 6>> bx;
  SE3 current = initial;
  std::vector<SE3> boards = boards0;
  {
    ceres::Problem problem(popt);
    build(problem, initial, boards0, x, bx);
    ceres::Solver::Options so;
    so.linear_solver_type = opt.joint ? ceres::SPARSE_SCHUR : ceres::DENSE_QR;
    so.max_num_iterations = opt.max_iterations;
    so.function_tolerance = 1e-12;
    so.gradient_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    res.converged = summary.termination_type == ceres::CONVERGENCE;
    res.iterations = int(summary.iterations.size());
    current = applyDelta(initial, x);
    for (std::size_t k = 0; k < use.size(); ++k) boards[k] = applyDelta(boards0[k], bx[k].data());
  }
  res.T_cam_lidar = current;
  res.T_cam_board = boards;

  // Unscaled point-to-plane RMS against the (refined, for joint) board planes.
  double s = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < use.size(); ++k) {
    const Plane pl = opt.joint ? boardPlaneInCamera(boards[k]) : obs[use[k]].cam_plane;
    for (const auto& p : obs[use[k]].lidar_points) {
      s += std::pow(pl.distance(current * p), 2);
      ++n;
    }
  }
  res.point_to_plane_rms_m = n ? std::sqrt(s / double(n)) : 0;

  // Covariance of the extrinsic delta at the solution.
  {
    double x2[6] = {0, 0, 0, 0, 0, 0};
    std::vector<std::array<double, 6>> bx2;
    ceres::Problem problem(popt);
    build(problem, current, boards, x2, bx2);
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    copt.null_space_rank = -1;
    if (opt.joint) copt.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance cov(copt);
    std::vector<std::pair<const double*, const double*>> blocks{{x2, x2}};
    if (cov.Compute(blocks, &problem)) {
      double c[36];
      cov.GetCovarianceBlock(x2, x2, c);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) res.covariance(i, j) = c[i * 6 + j];
      res.covariance_ok = true;
    }
  }
  return res;
}

namespace {

double pointToPlaneRms(const std::vector<PlaneObservation>& obs, const std::vector<std::size_t>& use, const SE3& T) {
  double s = 0;
  std::size_t n = 0;
  for (auto i : use)
    for (const auto& p : obs[i].lidar_points) {
      s += std::pow(obs[i].cam_plane.distance(T * p), 2);
      ++n;
    }
  return n ? std::sqrt(s / double(n)) : 0;
}

}  // namespace

ExtrinsicsReport calibrateExtrinsics(const std::vector<PlaneObservation>& obs, const PinholeRadTan& camera,
                                     const BoardSpec& board, const ExtrinsicsOptions& opt) {
  ExtrinsicsReport rep;
  if (int(obs.size()) < std::max(3, opt.min_views))
    throw CalibrationError("extrinsics: " + std::to_string(obs.size()) +
                           " view(s) with the board found by both sensors, need at least " +
                           std::to_string(std::max(3, opt.min_views)) +
                           "; show the board to both sensors at several distances and tilts");
  std::vector<Vec3> normals;
  for (const auto& o : obs) {
    normals.push_back(o.cam_plane.normal);
    rep.plane_fit_rms_m.push_back(o.plane_fit_rms_m);
  }
  rep.condition = normalsCondition(normals);
  if (!(rep.condition <= opt.condition_fail)) {
    std::ostringstream m;
    m << "extrinsics: the board poses are too alike (condition of the stacked normals " << rep.condition
      << ", limit " << opt.condition_fail
      << "): the translation along the common normal cannot be separated; tilt the board left/right and up/down "
         "by 20 degrees or more";
    throw CalibrationError(m.str());
  }
  if (rep.condition > opt.condition_warn) {
    std::ostringstream m;
    m << "board poses are rather alike (normal condition " << rep.condition << " > " << opt.condition_warn
      << "); more tilted views would make the result firmer";
    rep.warnings.push_back(m.str());
  }

  rep.closed_form_views = selectThreePlanes(normals);
  rep.closed_form = closedFormExtrinsic(obs, {rep.closed_form_views[0], rep.closed_form_views[1],
                                              rep.closed_form_views[2]});
  std::vector<std::size_t> all(obs.size());
  std::iota(all.begin(), all.end(), 0);

  RefineOptions ro = opt.refine;
  ro.joint = false;
  const RefineResult refined = refineExtrinsic(obs, all, rep.closed_form, camera, board, ro);
  rep.refined = refined.T_cam_lidar;
  rep.T_cam_lidar = refined.T_cam_lidar;
  rep.converged = refined.converged;
  rep.covariance = refined.covariance;
  rep.covariance_ok = refined.covariance_ok;
  rep.point_to_plane_rms_m = refined.point_to_plane_rms_m;
  if (opt.run_joint) {
    ro.joint = true;
    const RefineResult joint = refineExtrinsic(obs, all, refined.T_cam_lidar, camera, board, ro);
    rep.joint = joint.T_cam_lidar;
    rep.T_cam_lidar = joint.T_cam_lidar;
    rep.converged = rep.converged && joint.converged;
    if (joint.covariance_ok) {
      rep.covariance = joint.covariance;
      rep.covariance_ok = true;
    }
    rep.point_to_plane_rms_m = pointToPlaneRms(obs, all, joint.T_cam_lidar);
  }
  rep.views_used = obs.size();
  for (int k = 0; k < 3; ++k) {
    rep.std_rot_deg[k] = std::sqrt(std::max(0.0, rep.covariance(k, k))) * 180.0 / M_PI;
    rep.std_trans_m[k] = std::sqrt(std::max(0.0, rep.covariance(3 + k, 3 + k)));
  }

  // Held-out check: k-fold over the views, each fold scored with the extrinsic fitted on the others.
  const int folds = std::min<int>(opt.holdout_folds, int(obs.size()));
  double s = 0;
  std::size_t n = 0;
  if (folds >= 2) {
    for (int f = 0; f < folds; ++f) {
      std::vector<std::size_t> train, test;
      for (std::size_t i = 0; i < obs.size(); ++i) (int(i % std::size_t(folds)) == f ? test : train).push_back(i);
      std::vector<Vec3> tn;
      for (auto i : train) tn.push_back(normals[i]);
      if (train.size() < 3 || !(normalsCondition(tn) <= opt.condition_fail)) continue;
      RefineOptions fo = opt.refine;
      fo.joint = false;
      const SE3 T = refineExtrinsic(obs, train, rep.refined, camera, board, fo).T_cam_lidar;
      for (auto i : test)
        for (const auto& p : obs[i].lidar_points) {
          s += std::pow(obs[i].cam_plane.distance(T * p), 2);
          ++n;
        }
    }
  }
  rep.holdout_rms_m = n ? std::sqrt(s / double(n)) : 0;
  return rep;
}

}  // namespace thermomap
