#pragma once
// Two-way direct verification of a loop candidate (the paper's cross-validation): the current keyframe's
// LiDAR points aligned into the candidate's image gives T_cand_cur, the candidate's points aligned into the
// current image gives T_cur_cand, each with the affine brightness model (a I + b, a and b solved alternately
// with the pose by the tracking aligner) because the scene's temperature drifts between visits. Accepted
// only if both converged with enough valid points and inliers and ||log(T_cand_cur T_cur_cand)|| < epsilon.
// Wraps the tracking module's DirectAligner (no second aligner here).
#include <memory>
#include <vector>

#include "thermomap/tracking/direct_aligner.h"
#include "thermomap/tracking/tracker.h"

namespace thermomap {

// The tracking defaults with more iterations and a looser stop: a loop starts farther from the solution
// than a frame from its keyframe, and "converged" must mean the step died out, not the budget ran out.
inline AlignmentParams loopAlignmentDefaults() {
  AlignmentParams a;
  a.max_iterations = 40;
  a.convergence_eps = 1e-4;
  return a;
}

struct LoopVerifierParams {
  AlignmentParams align = loopAlignmentDefaults();  // affine on (the paper); affine = false for the ablation
  int pyramid_levels = 4;
  double max_cross_error = 0.05;      // epsilon on ||log(T_cand_cur T_cur_cand)|| ([w (rad), v (m)] norm)
  double min_valid_ratio = 0.35;      // of the reference points landing in the other image
  double min_inlier_ratio = 0.55;
  // A residual counts as an inlier below this many kelvin (absolute, converted with counts_per_kelvin). The
  // aligner's own test (3 x its re-estimated t scale) is relative: it rises with any systematic misfit, so an
  // alignment that cannot model a temperature drift (no affine terms) still "has" 95% inliers. <= 0: relative.
  double inlier_threshold_k = 0.5;
  double counts_per_kelvin = 25.0;    // the rig's radiometry near 20 C (LoopCloser sets it from the calibration)
  int min_valid_points = 60;
  double max_affine_gain_dev = 0.5;   // |a - 1| above this: not the same surfaces
  double max_translation_m = 4.0;     // a loop edge longer than this is not a revisit the aligner can see
};

struct AlignmentSummary {
  SE3 T;                 // T_target_ref
  Affine affine;
  bool converged = false, ok = false;
  int points = 0, valid = 0;
  double valid_ratio = 0, inlier_ratio = 0, rms = 0, sigma = 0;
  Mat6 information = Mat6::Zero();
};

struct LoopVerification {
  bool accepted = false;
  const char* reason = "";           // why rejected ("" when accepted)
  AlignmentSummary cur_to_cand;      // T = T_cand_cur (current keyframe's points)
  AlignmentSummary cand_to_cur;      // T = T_cur_cand (candidate's points)
  double cross_error = 0;            // ||log(T_cand_cur T_cur_cand)||
  SE3 T_cand_cur;                    // the loop constraint (mean of both directions)
  Mat6 information = Mat6::Zero();   // of T_cand_cur for a right perturbation T exp(d), [w, v]
};

class LoopVerifier {
 public:
  explicit LoopVerifier(const LoopVerifierParams& params = {});
  ~LoopVerifier();

  // `initial_T_cand_cur`: starting guesses (e.g. identity and the pose-graph relative pose); the best
  // converged alignment per direction is kept.
  LoopVerification verify(const Keyframe& current, const Keyframe& candidate,
                          const std::vector<SE3>& initial_T_cand_cur);

  // The same for explicit references/images (tests): ref_a is seen in image_b and vice versa.
  LoopVerification verify(const AlignmentReference& ref_cur, const Pyramid& image_cur,
                          const AlignmentReference& ref_cand, const Pyramid& image_cand,
                          const std::vector<SE3>& initial_T_cand_cur);
  const LoopVerifierParams& params() const { return P_; }

 private:
  AlignmentSummary best(const AlignmentReference& ref, const Pyramid& target, const std::vector<SE3>& initial);
  LoopVerifierParams P_;
  std::unique_ptr<DirectAligner> aligner_;
};

}  // namespace thermomap
