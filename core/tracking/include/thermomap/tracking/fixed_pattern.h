#pragma once
// Scene-based estimate of the thermal camera's fixed-pattern noise (per-pixel offsets and column stripes).
//
// A microbolometer's residual non-uniformity is fixed to the sensor: it does not move with the scene. On a
// plain, uniform surface (the end wall of a corridor) it is the strongest image structure, and a direct
// aligner then prefers zero image motion (every frame "sticks" to its keyframe). This estimator learns the
// pattern from the frames themselves, as a scene-based NUC does: the high-pass part of each frame (the frame
// minus its local mean) is averaged over time, but only while the image moves, so the scene's own detail
// averages out and what stays is what is fixed to the sensor. Tracking subtracts the estimate before it builds
// its pyramid; the raw frames (map, loop closing, storage) are never changed.
#include <cstdint>
#include <vector>

namespace thermomap {

struct FixedPatternParams {
  bool enabled = false;  // opt-in: measured worse on the simulated scenes so far (docs/tracking.md)
  int radius_px = 2;               // local mean over (2r+1)^2 pixels: the high-pass cut-off
  double time_constant_frames = 300;  // exponential average once warm (10 s at 30 Hz)
  double min_motion_px = 2.0;      // image motion between two updates (decorrelates the scene)
  double clamp_sigmas = 4.0;       // high-pass values beyond this many robust sigmas (scene edges) are clipped
  int warmup_updates = 20;         // updates before the estimate is applied
};

class FixedPatternEstimator {
 public:
  explicit FixedPatternEstimator(const FixedPatternParams& params = {}) : P_(params) {}

  // Adds one frame (float counts, row-major) to the estimate. The caller decides when the image has moved.
  void update(const float* image, int width, int height);
  // Subtracts the estimate from the image in place (no-op until warm or when the size differs).
  void apply(float* image, int width, int height) const;

  bool ready() const { return updates_ >= P_.warmup_updates && !fpn_.empty(); }
  int updates() const { return updates_; }
  const std::vector<float>& estimate() const { return fpn_; }
  int width() const { return w_; }
  int height() const { return h_; }
  const FixedPatternParams& params() const { return P_; }
  void reset();

 private:
  FixedPatternParams P_;
  int w_ = 0, h_ = 0, updates_ = 0;
  std::vector<float> fpn_;
  std::vector<float> hp_, ring_;  // scratch: high-pass image, rows leaving the box window
  std::vector<double> col_;       // running column sums
};

}  // namespace thermomap
