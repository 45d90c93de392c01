#include "thermomap/loop/pose_graph.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <chrono>

namespace thermomap {
namespace {

struct EdgeCost {
  EdgeCost(const SE3& meas, const Mat6& sqrt_info)
      : q_meas_inv(meas.so3().quaternion().conjugate()), t_meas(meas.translation()), L(sqrt_info) {}

  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* qj, const T* tj, T* res) const {
    Eigen::Map<const Eigen::Quaternion<T>> Qi(qi), Qj(qj);
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> Ti(ti), Tj(tj);
    // T_i^-1 T_j
    const Eigen::Quaternion<T> qij = Qi.conjugate() * Qj;
    const Eigen::Matrix<T, 3, 1> tij = Qi.conjugate() * (Tj - Ti);
    // T_meas^-1 T_ij
    const Eigen::Quaternion<T> qm = q_meas_inv.cast<T>();
    const Eigen::Quaternion<T> qe = qm * qij;
    const Eigen::Matrix<T, 3, 1> te = qm * (tij - t_meas.cast<T>());
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = T(2.0) * qe.vec() * (qe.w() < T(0) ? T(-1) : T(1));
    e.template tail<3>() = te;
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(res);
    r = L.cast<T>() * e;
    return true;
  }
  Eigen::Quaterniond q_meas_inv;
  Vec3 t_meas;
  Mat6 L;
};

// Upper-triangular square root of a (regularised) information matrix: L^T L = Info.
Mat6 sqrtInformation(const Mat6& info, const PoseGraphParams& P) {
  const Mat6 sym = 0.5 * (info + info.transpose());
  Eigen::SelfAdjointEigenSolver<Mat6> es(sym);
  Vec6 ev = es.eigenvalues();
  for (int i = 0; i < 6; ++i) ev[i] = std::sqrt(std::min(std::max(ev[i], P.information_floor), P.max_information));
  return ev.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

void PoseGraph::setNode(int id, const SE3& T) {
  nodes_[id] = T;
  if (fixed_ < 0 || id < fixed_) fixed_ = id;
}

void PoseGraph::addEdge(const PoseGraphEdge& e) { edges_.push_back(e); }

SE3 PoseGraph::edgeError(const PoseGraphEdge& e) const {
  return e.T_from_to.inverse() * nodes_.at(e.from).inverse() * nodes_.at(e.to);
}

PoseGraphSummary PoseGraph::optimize(const PoseGraphParams& P) {
  PoseGraphSummary out;
  const auto t0 = std::chrono::steady_clock::now();
  if (nodes_.size() < 2 || edges_.empty()) return out;
  struct Block {
    double q[4];  // x y z w (Eigen's storage order)
    double t[3];
  };
  std::map<int, Block> blocks;
  for (const auto& [id, T] : nodes_) {
    Block b;
    const Eigen::Quaterniond q = T.so3().quaternion();
    b.q[0] = q.x();
    b.q[1] = q.y();
    b.q[2] = q.z();
    b.q[3] = q.w();
    for (int i = 0; i < 3; ++i) b.t[i] = T.translation()[i];
    blocks[id] = b;
  }
  ceres::Problem problem;
  auto* manifold = new ceres::EigenQuaternionManifold;  // owned by the problem (one instance for all blocks)
  for (auto& [id, b] : blocks) {
    problem.AddParameterBlock(b.q, 4, manifold);
    problem.AddParameterBlock(b.t, 3);
  }
  int residuals = 0;
  for (const auto& e : edges_) {
    auto fi = blocks.find(e.from), fj = blocks.find(e.to);
    if (fi == blocks.end() || fj == blocks.end()) continue;
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 6, 4, 3, 4, 3>(
        new EdgeCost(e.T_from_to, sqrtInformation(e.information, P)));
    ceres::LossFunction* loss = e.loop && P.loop_loss_scale > 0 ? new ceres::CauchyLoss(P.loop_loss_scale) : nullptr;
    problem.AddResidualBlock(cost, loss, fi->second.q, fi->second.t, fj->second.q, fj->second.t);
    ++residuals;
  }
  if (residuals == 0) return out;
  if (blocks.count(fixed_)) {
    problem.SetParameterBlockConstant(blocks[fixed_].q);
    problem.SetParameterBlockConstant(blocks[fixed_].t);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  opt.max_num_iterations = P.max_iterations;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary sum;
  ceres::Solve(opt, &problem, &sum);
  out.converged = sum.termination_type == ceres::CONVERGENCE;
  out.iterations = int(sum.iterations.size());
  out.initial_cost = sum.initial_cost;
  out.final_cost = sum.final_cost;
  for (auto& [id, b] : blocks)
    nodes_[id] = SE3(SO3(Eigen::Quaterniond(b.q[3], b.q[0], b.q[1], b.q[2])), Vec3(b.t[0], b.t[1], b.t[2]));
  out.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace thermomap
