#pragma once
// Pose graph over keyframes, solved with Ceres (private). Nodes: T_world_kf (unit quaternion on Ceres'
// quaternion manifold + translation). Edges: measured T_i_j = T_world_i^-1 T_world_j with a 6x6
// information matrix in [w, v] order for a right perturbation T_i_j exp(d) (odometry: the tracking Hessian /
// sigma^2, which is for a left perturbation of T_this_prev = the same thing; loops: the verification's).
// Residual: sqrt(Info) * [2 vec(q_err); t_err] of T_err = T_ij_meas^-1 T_i^-1 T_j, the first-order [w, v]
// error. Loop edges can go through a Cauchy loss (PoseGraphParams::loop_loss_scale).
#include <map>
#include <vector>

#include "thermomap/geometry/se3.h"

namespace thermomap {

struct PoseGraphEdge {
  int from = -1, to = -1;
  SE3 T_from_to;
  Mat6 information = Mat6::Identity();
  bool loop = false;
};

struct PoseGraphParams {
  int max_iterations = 50;
  // Cauchy scale on whitened loop residuals (<= 0: none). Off by default: a true loop after a long drift has a
  // whitened residual of hundreds, which a robust kernel would ignore; loops are gated by the verification and
  // the drift bound before they get here.
  double loop_loss_scale = 0.0;
  double information_floor = 1e-6;       // eigenvalues below this (per unit) are lifted (rank-deficient Hessians)
  double max_information = 1e8;          // eigenvalues clamped here (over-confident tracking Hessians)
};

struct PoseGraphSummary {
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double solve_ms = 0;
};

class PoseGraph {
 public:
  void setNode(int id, const SE3& T_world_node);   // adds or moves a node
  void addEdge(const PoseGraphEdge& e);
  void setFixed(int id) { fixed_ = id; }            // gauge: this node does not move (default: smallest id)
  bool hasNode(int id) const { return nodes_.count(id) > 0; }
  const SE3& node(int id) const { return nodes_.at(id); }
  const std::map<int, SE3>& nodes() const { return nodes_; }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }

  PoseGraphSummary optimize(const PoseGraphParams& params = {});

  // How far the current node estimates are from satisfying an edge: T_from_to^-1 T_from^-1 T_to (identity when
  // the edge holds exactly). The edge's nodes must exist.
  SE3 edgeError(const PoseGraphEdge& e) const;

 private:
  std::map<int, SE3> nodes_;
  std::vector<PoseGraphEdge> edges_;
  int fixed_ = -1;
};

}  // namespace thermomap
