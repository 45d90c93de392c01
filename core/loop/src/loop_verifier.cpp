#include "thermomap/loop/loop_verifier.h"

#include "thermomap/tracking/tracking_frame.h"

namespace thermomap {

LoopVerifier::LoopVerifier(const LoopVerifierParams& p) : P_(p), aligner_(std::make_unique<DirectAligner>()) {}
LoopVerifier::~LoopVerifier() = default;

AlignmentSummary LoopVerifier::best(const AlignmentReference& ref, const Pyramid& target,
                                    const std::vector<SE3>& initial) {
  AlignmentSummary out;
  double best_score = -1;
  AlignmentParams ap = P_.align;
  if (P_.inlier_threshold_k > 0) ap.inlier_threshold = P_.inlier_threshold_k * P_.counts_per_kelvin;
  for (const SE3& init : initial) {
    const AlignmentResult r = aligner_->align(ref, target, init, Affine{}, ap);
    const double score = (r.ok ? 1.0 : 0.0) + (r.converged ? 1.0 : 0.0) + r.inlier_ratio * r.valid_ratio;
    if (score <= best_score) continue;
    best_score = score;
    out.T = r.T_cam_world;
    out.affine = r.affine.empty() ? Affine{} : r.affine[0];
    out.converged = r.converged;
    out.ok = r.ok;
    out.points = r.points;
    out.valid = r.valid;
    out.valid_ratio = r.valid_ratio;
    out.inlier_ratio = r.inlier_ratio;
    out.rms = r.rms;
    out.sigma = r.sigma;
    out.information = r.information;
    // Good enough from this start: the other starts would cost alignments for nothing.
    if (r.ok && r.converged && r.valid >= P_.min_valid_points && r.valid_ratio >= P_.min_valid_ratio &&
        r.inlier_ratio >= P_.min_inlier_ratio)
      break;
  }
  return out;
}

LoopVerification LoopVerifier::verify(const AlignmentReference& ref_cur, const Pyramid& image_cur,
                                      const AlignmentReference& ref_cand, const Pyramid& image_cand,
                                      const std::vector<SE3>& initial_T_cand_cur) {
  LoopVerification v;
  std::vector<SE3> inv;
  for (const auto& T : initial_T_cand_cur) inv.push_back(T.inverse());
  v.cur_to_cand = best(ref_cur, image_cand, initial_T_cand_cur);
  v.cand_to_cur = best(ref_cand, image_cur, inv);
  v.cross_error = (v.cur_to_cand.T * v.cand_to_cur.T).log().norm();
  // Mean of the two estimates: halfway between T_cand_cur and inverse(T_cur_cand).
  v.T_cand_cur = SE3::interpolate(v.cur_to_cand.T, v.cand_to_cur.T.inverse(), 0.5);
  // Information of T_cand_cur for a RIGHT perturbation (T exp(d), the pose graph's residual): the aligner's
  // information is for a left perturbation of its X. Direct estimate: left d_l = Ad(T) d_r. Reverse estimate
  // (X = T_cur_cand = T_cand_cur^-1): T_cand_cur exp(d) = (exp(-d) T_cur_cand)^-1, its left information as is.
  const Mat6 Ad = v.T_cand_cur.adjoint();
  v.information = Ad.transpose() * v.cur_to_cand.information * Ad + v.cand_to_cur.information;

  auto sane = [&](const AlignmentSummary& a) {
    return a.ok && a.converged && a.valid >= P_.min_valid_points && a.valid_ratio >= P_.min_valid_ratio &&
           a.inlier_ratio >= P_.min_inlier_ratio && std::abs(a.affine.a - 1.0) <= P_.max_affine_gain_dev;
  };
  if (!sane(v.cur_to_cand) || !sane(v.cand_to_cur)) v.reason = "alignment not converged or too few inliers";
  else if (v.cross_error >= P_.max_cross_error) v.reason = "two-way check: alignments disagree";
  else if (v.T_cand_cur.translation().norm() > P_.max_translation_m) v.reason = "relative pose too long";
  else v.accepted = true;
  return v;
}

LoopVerification LoopVerifier::verify(const Keyframe& cur, const Keyframe& cand,
                                      const std::vector<SE3>& initial_T_cand_cur) {
  if (!cur.reference || !cand.reference || !cur.raw || !cand.raw) {
    LoopVerification v;
    v.reason = "keyframe without reference points or image";
    return v;
  }
  const TrackingFrame fc = TrackingFrame::build(cur.raw, P_.pyramid_levels);
  const TrackingFrame fk = TrackingFrame::build(cand.raw, P_.pyramid_levels);
  return verify(*cur.reference, fc.pyramid, *cand.reference, fk.pyramid, initial_T_cand_cur);
}

}  // namespace thermomap
