#pragma once
// Direct sparse alignment on raw thermal counts (the paper's tracking and local refinement).
//
// Residual per pattern pixel k of point p (DSO's 8-pixel pattern):
//   r_k = I_t(pi(T p) + o_k) - (a (I_r(pi_r(p) + o_k) - m_r) + b)
// weighted by the t-distribution (nu = 5) with its scale re-estimated every iteration, minimised by
// Levenberg-damped Gauss-Newton over SE(3), coarse to fine. The pose Jacobians are taken at the reference
// (inverse compositional: constant per point, precomputed once per keyframe with the reference patch
// values); the affine brightness (a, b) is solved in closed form between pose steps (alternation).
//
// Several references (the keyframe window) can be aligned at once against one target: the unknown is then
// X = T_cam_world and reference i is seen through T_i = X * T_world_kf_i (the paper's E_refine).
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/image.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/tracking/depth_sampler.h"

namespace thermomap {

class GeometricTerm;

// DSO's 8-pixel sparse pattern (pixel offsets, the same at every pyramid level).
constexpr int kPatternSize = 8;
extern const int kPattern[kPatternSize][2];

// Pinhole + radial-tangential projection in float for the inner loop.
struct FastCamera {
  float fx = 0, fy = 0, cx = 0, cy = 0, k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool distorted = false;
  explicit FastCamera(const PinholeRadTan& c = PinholeRadTan());
  inline void project(float x, float y, float z, float& u, float& v) const {
    const float iz = 1.f / z;
    float xn = x * iz, yn = y * iz;
    if (distorted) {
      const float r2 = xn * xn + yn * yn;
      const float rad = 1.f + r2 * (k1 + r2 * (k2 + r2 * k3));
      const float xd = xn * rad + 2.f * p1 * xn * yn + p2 * (r2 + 2.f * xn * xn);
      const float yd = yn * rad + p1 * (r2 + 2.f * yn * yn) + 2.f * p2 * xn * yn;
      xn = xd;
      yn = yd;
    }
    u = fx * xn + cx;
    v = fy * yn + cy;
  }
};

// Precomputed reference data of one keyframe: per level, the points that land on distinct pixels, their
// pattern values and their per-pixel pose Jacobians (structure of arrays, [point][param][pattern]).
class AlignmentReference {
 public:
  struct Level {
    int width = 0, height = 0;
    FastCamera camera;
    int n = 0;
    std::vector<float> x, y, z;  // reference-frame points
    // Reference-frame displacement of the point's surface (taken fronto-parallel) for one level pixel in u and
    // in v: the pattern is warped into the target through these (n * 6: du xyz, dv xyz).
    std::vector<float> dpix;
    std::vector<float> value;    // n * 8, reference values minus `mean`
    std::vector<float> jac;      // n * 48: d r / d delta (before the factor -a), [w, v] ordering
    std::vector<int> source;     // index into points()
    float mean = 0;
  };

  AlignmentReference() = default;
  // `pyramid` must carry gradients. `camera` is the level-0 model (distortion included).
  AlignmentReference(const Pyramid& pyramid, const PinholeRadTan& camera, const CameraPoints& points);

  int levels() const { return int(levels_.size()); }
  const Level& level(int l) const { return levels_[std::size_t(l)]; }
  const CameraPoints& points() const { return points_; }
  const PinholeRadTan& camera() const { return camera_; }

 private:
  PinholeRadTan camera_;
  CameraPoints points_;
  std::vector<Level> levels_;
};

struct AlignmentParams {
  int max_iterations = 6;         // per level
  int finest_level = 0;
  int coarsest_level = -1;        // -1: the coarsest the reference has
  double nu = 5.0;
  double convergence_eps = 1e-5;  // |delta| (rad, m) below which a level stops
  bool affine = true;             // solve (a, b) alternately with the pose
  double affine_gain_prior = 400.0;  // counts^2: pulls a towards 1 when the scene has little contrast
  double inlier_threshold = 0.0;  // |r| in counts counted as inlier; <= 0: 3 * final sigma
  double initial_lambda = 1e-5;
  // Warp the 8-pixel pattern into the target with the local affine map of the motion (the point's surface
  // taken fronto-parallel in the reference) instead of DSO's fixed pixel offsets. Over keyframe baselines of
  // metres the image of a patch grows or shrinks by tens of percent; fixed offsets then compare differently
  // sized patches and bias the solution towards less looming (the odometry comes out ~1-2 % short).
  bool warp_pattern = true;
  // > nu: the finest level first runs with this t-distribution dof (nearly quadratic), then with nu. Undoes
  // the coarse levels' bias instead of locking it in with nu's weights. <= nu: off.
  double finest_gnc_nu = 100.0;
  int gnc_level = 0;               // that pass runs at finest_level + gnc_level
  int finest_gnc_iterations = 4;  // iterations of that first pass (at most max_iterations)
  // Optional Gaussian prior on the unknown X (e.g. the constant-velocity prediction): adds
  // e^T prior_information e with e = log(X prior_center^-1) (left perturbation, [w, v]), scaled by sigma^2 so
  // it is in the units of the photometric system. Where the images constrain the pose well the prior is
  // negligible; along directions the images do not constrain (a plain wall, a corridor's depth axis) the
  // solution stays at the prediction instead of following noise and fixed-pattern structure.
  bool use_prior = false;
  SE3 prior_center;
  Vec6 prior_information = Vec6::Zero();  // diagonal, 1/rad^2 and 1/m^2
  Mat6 prior_matrix = Mat6::Zero();       // full information added to the diagonal (e.g. LiDAR alignment)
  // Joint alignment (joint_alignment.h): point-to-plane residuals of the sweep, re-linearised at every state
  // and added to the photometric normal equations (scaled by sigma^2 like the prior). Not owned; null: image only.
  GeometricTerm* geometry = nullptr;
  double geometric_weight = 1.0;
  double photometric_weight = 1.0;  // 0: the geometry alone (a keyframe whose image has no texture)
  double degeneracy_ratio = 0.1;    // see JointParams
  int geometry_coarsest_level = 1;  // the geometric term joins at this level and finer
  double degeneracy_length_m = 2.0;
  bool hand_photometric = false;    // see JointParams
  // The frame's motion per second as a left perturbation of X (X a time tau later is about exp(tau * this) X;
  // zero: unknown). With the geometric term, each term's own optimum along it is measured (AlignmentResult::
  // shift_image_s, shift_sweep_s): where the image and the sweep disagree in time.
  Vec6 motion_twist = Vec6::Zero();
};

struct Affine {
  double a = 1.0, b = 0.0;
};

struct AlignmentResult {
  SE3 T_cam_world;                // X (single reference: T_target_ref)
  std::vector<Affine> affine;     // per reference
  int points = 0;                 // points at the finest level, all references
  int valid = 0;                  // of them projected inside the target
  double valid_ratio = 0;
  double sigma = 0;               // t scale at the finest level (first reference)
  double rms = 0;                 // RMS residual of valid pattern pixels (counts)
  double inlier_ratio = 0;        // valid pattern pixels with |r| < threshold
  double condition = 0;           // condition number of the Jacobi-normalised Hessian (finest level)
  Mat6 information = Mat6::Zero();  // Hessian / sigma^2 at the finest level, for X (left perturbation)
  int iterations = 0;
  bool converged = false;
  bool ok = false;                // numerically sane with at least a few valid points
  std::vector<Eigen::Vector2f> tracked_pixels;  // finest-level target pixels of valid points (level 0 units)
  // Joint alignment (finest level): matched sweep points, their robust scale, the geometric information, and
  // the directions each term did not constrain and handed to the other (counts; weakest eigen-direction of
  // each term, scaled coordinates [w * degeneracy_length_m, v]).
  int geo_matched = 0, geo_points = 0;
  double geo_sigma = 0;
  Mat6 geo_information = Mat6::Zero();
  int photo_handed = 0, geo_handed = 0;
  bool photo_degenerate = false, geo_degenerate = false;
  Vec6 photo_weakest = Vec6::Zero(), geo_weakest = Vec6::Zero();
  // With AlignmentParams::motion_twist and the geometric term: each term's own optimum along the motion from
  // the final pose, the other directions held (one Gauss-Newton step of the term alone, in seconds of motion),
  // and each term's information along it (1/s^2). The sweep's minus the image's is how much older the image
  // looks than the time it was taken to show (calibrate_time.h).
  double shift_image_s = 0, shift_sweep_s = 0;
  double shift_info_image = 0, shift_info_sweep = 0;
};

class DirectAligner {
 public:
  DirectAligner();
  ~DirectAligner();
  DirectAligner(const DirectAligner&) = delete;
  DirectAligner& operator=(const DirectAligner&) = delete;

  // Aligns one reference: T_target_ref starts at `initial` (e.g. constant velocity).
  AlignmentResult align(const AlignmentReference& ref, const Pyramid& target, const SE3& initial,
                        const Affine& initial_affine, const AlignmentParams& params, bool want_pixels = false);

  // Window: X = T_cam_world, reference i seen through X * T_world_ref[i].
  AlignmentResult alignWindow(const std::vector<const AlignmentReference*>& refs,
                              const std::vector<SE3>& T_world_ref, const Pyramid& target,
                              const SE3& initial_T_cam_world, const std::vector<Affine>& initial_affine,
                              const AlignmentParams& params, bool want_pixels = false);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
