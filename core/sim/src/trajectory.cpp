#include "thermomap/sim/trajectory.h"

#include <cmath>
#include <random>

namespace thermomap::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;

std::vector<Vec3> chaikin(std::vector<Vec3> p, bool closed, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    std::vector<Vec3> q;
    const std::size_t n = p.size();
    if (n < 3) return p;
    if (!closed) q.push_back(p.front());
    const std::size_t m = closed ? n : n - 1;
    for (std::size_t i = 0; i < m; ++i) {
      const Vec3& a = p[i];
      const Vec3& b = p[(i + 1) % n];
      q.push_back(0.75 * a + 0.25 * b);
      q.push_back(0.25 * a + 0.75 * b);
    }
    if (!closed) q.push_back(p.back());
    p.swap(q);
  }
  return p;
}
}  // namespace

SE3 Trajectory::T_rig_cam() {
  Mat3 R;
  R.col(0) = Vec3(0, -1, 0);
  R.col(1) = Vec3(0, 0, -1);
  R.col(2) = Vec3(1, 0, 0);
  return SE3(SO3(R), Vec3::Zero());
}

SE3 defaultTCamLidar() {
  Mat3 R;
  R.col(0) = Vec3(0, 0, 1);
  R.col(1) = Vec3(-1, 0, 0);
  R.col(2) = Vec3(0, -1, 0);
  // A real mount is never perfectly aligned.
  const SO3 mount = SO3::fromRPY(0.4 * kDeg, -0.6 * kDeg, 0.5 * kDeg);
  return SE3(SO3(R) * mount, Vec3(0.012, -0.101, -0.024));
}

Trajectory::Trajectory(const TrajectoryConfig& c) : config_(c) {
  std::mt19937_64 rng(c.seed * 7919 + 13);
  std::uniform_real_distribution<double> ph(0, 2 * M_PI);
  for (double& p : phases_) p = ph(rng);
  if (c.style == TrajectoryConfig::Style::Static || c.waypoints.size() < 2) {
    dense_ = {c.static_pose.translation()};
    cum_ = {0.0};
    return;
  }
  // Corners are rounded within corner_radius_m: extra points at that distance from each corner keep the
  // corner cutting local (a corridor corner must not cut through the walls).
  std::vector<Vec3> wp;
  const std::size_t n = c.waypoints.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = c.waypoints[i];
    const bool has_prev = c.closed || i > 0, has_next = c.closed || i + 1 < n;
    if (has_prev) {
      const Vec3& q = c.waypoints[(i + n - 1) % n];
      const double L = (p - q).norm();
      if (L > 2.2 * c.corner_radius_m) wp.push_back(p + (q - p) * (c.corner_radius_m / L));
    }
    wp.push_back(p);
    if (has_next) {
      const Vec3& q = c.waypoints[(i + 1) % n];
      const double L = (q - p).norm();
      if (L > 2.2 * c.corner_radius_m) wp.push_back(p + (q - p) * (c.corner_radius_m / L));
    }
  }
  std::vector<Vec3> pts = chaikin(wp, c.closed, 5);
  if (c.closed) pts.push_back(pts.front());
  // Resample every 0.05 m.
  dense_.push_back(pts.front());
  cum_.push_back(0);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec3 a = pts[i - 1], b = pts[i];
    const double L = (b - a).norm();
    const int k = std::max(1, int(std::ceil(L / 0.05)));
    for (int j = 1; j <= k; ++j) {
      const Vec3 p = a + (b - a) * (double(j) / k);
      cum_.push_back(cum_.back() + (p - dense_.back()).norm());
      dense_.push_back(p);
    }
  }
}

double Trajectory::pathLengthM() const { return cum_.empty() ? 0.0 : cum_.back(); }

double Trajectory::lapTimeS() const {
  const double mean_speed = config_.style == TrajectoryConfig::Style::Vehicle
                                ? 0.5 * (config_.speed_min_mps + config_.speed_max_mps)
                                : config_.speed_mps;
  return mean_speed > 0 ? pathLengthM() / mean_speed : 0.0;
}

double Trajectory::distanceAt(double t) const {
  if (config_.style == TrajectoryConfig::Style::Vehicle) {
    // Speed varies smoothly between min and max over ~40 s (accelerating / braking).
    const double mid = 0.5 * (config_.speed_min_mps + config_.speed_max_mps);
    const double amp = 0.5 * (config_.speed_max_mps - config_.speed_min_mps);
    const double w = 2 * M_PI / 40.0;
    const double ph = double(config_.seed % 628) / 100.0;
    return mid * t - amp / w * (std::cos(w * t + ph) - std::cos(ph));
  }
  // Walking: speed modulated slightly by the gait.
  const double f = config_.gait_frequency_hz;
  return config_.speed_mps * t + (f > 0 ? 0.03 * config_.speed_mps / (2 * M_PI * f) * (1 - std::cos(2 * M_PI * f * t)) : 0);
}

SE3 Trajectory::poseAtDistance(double s) const {
  const double L = pathLengthM();
  if (config_.closed && L > 0) {
    s = std::fmod(s, L);
    if (s < 0) s += L;
  } else {
    s = std::clamp(s, 0.0, L);
  }
  auto posAt = [&](double q) -> Vec3 {
    if (config_.closed) {
      q = std::fmod(q, L);
      if (q < 0) q += L;
    } else {
      q = std::clamp(q, 0.0, L);
    }
    const auto it = std::upper_bound(cum_.begin(), cum_.end(), q);
    std::size_t i = std::size_t(std::max<std::ptrdiff_t>(1, it - cum_.begin()));
    if (i >= cum_.size()) i = cum_.size() - 1;
    const double seg = cum_[i] - cum_[i - 1];
    const double u = seg > 0 ? (q - cum_[i - 1]) / seg : 0;
    return dense_[i - 1] + u * (dense_[i] - dense_[i - 1]);
  };
  const Vec3 p = posAt(s);
  // Heading from a centred chord, so corners turn smoothly.
  Vec3 d = posAt(s + 1.0) - posAt(s - 1.0);
  if (d.head<2>().norm() < 1e-9) d = dense_.size() > 1 ? Vec3(dense_[1] - dense_[0]) : Vec3(Vec3::UnitX());
  const double yaw = std::atan2(d.y(), d.x());
  // Up a slope the camera looks up along it (negative pitch looks up), by pitch_follows_slope of its angle.
  const double pitch = config_.pitch_follows_slope > 0 ? -config_.pitch_follows_slope * std::atan2(d.z(), d.head<2>().norm()) : 0.0;
  return SE3(SO3::fromRPY(0, pitch, yaw), p);
}

SE3 Trajectory::T_world_rig(double t) const {
  const auto& c = config_;
  if (c.style == TrajectoryConfig::Style::Static || dense_.size() < 2) return c.static_pose;
  const SE3 base = poseAtDistance(distanceAt(t));
  // Smooth deterministic jitter: sums of sines with seeded phases and incommensurate frequencies.
  const auto& phases = phases_;
  auto smooth = [&](int k) {
    const double f = c.jitter_frequency_hz;
    return (std::sin(2 * M_PI * f * t + phases[k]) + 0.6 * std::sin(2 * M_PI * f * 2.31 * t + phases[k + 3]) +
            0.35 * std::sin(2 * M_PI * f * 5.17 * t + phases[(k + 6) % 9])) /
           1.95;
  };
  const double j = c.jitter_rot_deg * kDeg;
  Vec3 offset = Vec3::Zero();
  double roll = 0, pitch = c.pitch_deg * kDeg, yaw = c.yaw_offset_deg * kDeg;
  if (c.style == TrajectoryConfig::Style::Handheld) {
    const double g = 2 * M_PI * c.gait_frequency_hz * t;
    offset = Vec3(0, c.gait_sway_m * std::sin(0.5 * g), c.gait_bob_m * std::sin(g));
    roll += j * smooth(0) + 0.3 * kDeg * std::sin(0.5 * g);
    pitch += j * smooth(1) + 0.2 * kDeg * std::sin(g);
    yaw += j * smooth(2);
  } else {
    // Vehicle: suspension pitch/roll and a little road vibration.
    roll += j * smooth(0);
    pitch += j * smooth(1);
    offset = Vec3(0, 0, 0.01 * smooth(2));
  }
  const SE3 local(SO3::fromRPY(roll, pitch, yaw), offset);
  return base * local;
}

}  // namespace thermomap::sim
