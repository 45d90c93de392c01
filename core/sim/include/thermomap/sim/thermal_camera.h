#pragma once
// Thermal camera simulator (FLIR A65-like defaults): renders a Scene into raw counts with the artefacts of
// an uncooled microbolometer. Every artefact can be switched off (ThermalCameraConfig), so tests can measure
// each one.
#include <cstdint>
#include <memory>
#include <vector>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/radiometry.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"
#include "thermomap/sim/scene.h"

namespace thermomap::sim {

struct ThermalCameraConfig {
  // 640x512, 45 x 37 deg (13 mm lens) with mild barrel distortion.
  PinholeRadTan intrinsics = defaultIntrinsics();
  Radiometry radiometry;       // TLinear 0.04 K/count by default; Planck mode available
  double rate_hz = 30.0;
  int bits = 14;               // counts are clamped to [0, 2^bits - 1]

  // Anti-aliasing: samples per pixel on a fixed rotated-grid pattern (1 or 4).
  int samples_per_pixel = 4;

  bool temporal_noise = true;
  double netd_k = 0.050;       // temporal noise sigma (kelvin)

  bool fixed_pattern = true;   // per-pixel offset / gain and column stripes, constant over the session
  double fpn_offset_k = 0.08;  // sigma of the per-pixel offset
  double fpn_gain_sigma = 0.004;  // sigma of (gain - 1), applied to (T - 293.15)
  double column_stripe_k = 0.04;  // sigma of the per-column offset

  bool blur = true;            // optical blur (Gaussian PSF)
  double blur_sigma_px = 0.5;

  bool lag = true;             // microbolometer thermal time constant: smears motion
  double lag_tau_s = 0.010;

  bool vignetting = true;      // radial offset: corners read colder by vignetting_k
  double vignetting_k = 0.3;

  bool nuc = true;             // NUC / shutter events
  double nuc_period_s = 25.0;  // first event at nuc_first_s, then every nuc_period_s
  double nuc_first_s = 12.0;
  double nuc_freeze_s = 0.5;   // frames repeat the last pre-NUC image for this long
  double nuc_offset_jump_k = 0.15;  // sigma of the global offset change after each NUC
  std::vector<double> nuc_times_s;  // when not empty: the shutter events at these times instead (a NUC storm)

  // Stored in the session's calibration.yaml.
  static PinholeRadTan defaultIntrinsics();
  // All noise and artefacts off, one sample per pixel (exact pixel-centre rendering).
  void disableArtefacts();
};

// Noise-free per-pixel ground truth (pixel centre ray, no blur, lag, vignetting or noise).
struct ThermalTruth {
  int width = 0, height = 0;
  std::vector<float> temp_k;   // apparent temperature, row-major
  std::vector<float> depth_m;  // z in the camera frame; 0 where the ray hit the sky
  std::vector<int> material;   // -1 for sky
};

class ThermalCameraSim {
 public:
  ThermalCameraSim(const Scene& scene, const ThermalCameraConfig& config, std::uint64_t seed, int threads = 2);
  ~ThermalCameraSim();
  ThermalCameraSim(const ThermalCameraSim&) = delete;
  ThermalCameraSim& operator=(const ThermalCameraSim&) = delete;

  // Renders the frame exposed at time_s. pose(t) gives T_world_cam at any time (the lag integrates over
  // the recent past). Frames must be requested in increasing time for NUC freezes and noise to be
  // sequence-consistent; the result is deterministic for a given seed and sequence of calls.
  ThermalFrame render(const std::function<SE3(double)>& T_world_cam, double time_s, std::uint64_t index = 0);
  // Convenience: static pose.
  ThermalFrame render(const SE3& T_world_cam, double time_s, std::uint64_t index = 0);

  // Kelvin image before quantisation (same artefacts as render), for tests.
  std::vector<float> renderKelvin(const std::function<SE3(double)>& T_world_cam, double time_s);

  // Exact pixel-centre truth.
  ThermalTruth renderTruth(const SE3& T_world_cam, double time_s) const;

  // True if the frame at time_s falls inside a NUC freeze.
  bool frozenAt(double time_s) const;
  const ThermalCameraConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::sim
