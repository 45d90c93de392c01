#include "thermomap/gui/display_cloud.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "thermomap/geometry/radiometry.h"

namespace thermomap::gui {

namespace {
std::pair<double, double> quantileRange(std::vector<float> v, double q_lo, double q_hi) {
  v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {0, 1};
  auto at = [&v](double q) {
    auto k = std::size_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return double(v[k]);
  };
  double lo = at(q_lo), hi = at(q_hi);
  if (hi - lo < 1e-3) hi = lo + 1.0;
  return {lo, hi};
}

std::size_t strideFor(std::size_t n, std::size_t budget) {
  budget = std::max<std::size_t>(1, budget);
  return n <= budget ? 1 : (n + budget - 1) / budget;
}
}  // namespace

namespace {
std::atomic<std::size_t> g_stream{kSoftwareGlBudgets.stream}, g_interactive{kSoftwareGlBudgets.interactive},
    g_still{kSoftwareGlBudgets.still};
}  // namespace

PointBudgets pointBudgets() { return {g_stream.load(), g_interactive.load(), g_still.load()}; }

void setPointBudgets(const PointBudgets& b) {
  g_stream = std::max<std::size_t>(1000, b.stream);
  g_interactive = std::max<std::size_t>(1000, b.interactive);
  g_still = std::max<std::size_t>(1000, b.still);
}

DisplayCloudPtr makeDisplayCloud(const ThermoCloud& cloud, std::size_t budget,
                                 std::optional<std::pair<double, double>> fixed_range_k) {
  auto d = std::make_shared<DisplayCloud>();
  d->scalar = DisplayCloud::Scalar::Temperature;
  const std::size_t n = cloud.size();
  d->source_points = n;
  const std::size_t k = strideFor(n, budget), m = n / k;
  d->xyz.resize(3 * m);
  d->scalars.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const Eigen::Vector3f& p = cloud.xyz[i * k];
    d->xyz[3 * i] = p.x();
    d->xyz[3 * i + 1] = p.y();
    d->xyz[3 * i + 2] = p.z();
    d->scalars[i] = float(double(cloud.temp_k[i * k]) - kZeroCelsiusK);
  }
  if (fixed_range_k)
    d->range = {fixed_range_k->first - kZeroCelsiusK, fixed_range_k->second - kZeroCelsiusK};
  else
    d->range = quantileRange(d->scalars, 0.02, 0.98);  // the strided sample is a fair sample of the cloud
  return d;
}

DisplayCloudPtr makeDisplayScan(const LidarScan& scan, const SE3* T_world_lidar, std::size_t budget) {
  auto d = std::make_shared<DisplayCloud>();
  d->scalar = DisplayCloud::Scalar::Height;
  const std::size_t n = scan.points.size();
  d->source_points = n;
  const std::size_t k = strideFor(n, budget), m = n / k;
  d->xyz.resize(3 * m);
  d->scalars.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const LidarPoint& p = scan.points[i * k];
    Eigen::Vector3d w(p.x, p.y, p.z);
    if (T_world_lidar) w = *T_world_lidar * w;
    d->xyz[3 * i] = float(w.x());
    d->xyz[3 * i + 1] = float(w.y());
    d->xyz[3 * i + 2] = float(w.z());
    d->scalars[i] = float(w.z());
  }
  d->range = quantileRange(d->scalars, 0.02, 0.98);
  return d;
}

DisplayCloudPtr subsample(const DisplayCloud& c, std::size_t budget) {
  auto d = std::make_shared<DisplayCloud>();
  d->scalar = c.scalar;
  d->source_points = c.source_points;
  d->range = c.range;
  const std::size_t n = c.size(), k = strideFor(n, budget), m = n / k;
  d->xyz.resize(3 * m);
  d->scalars.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    std::copy_n(c.xyz.begin() + std::ptrdiff_t(3 * i * k), 3, d->xyz.begin() + std::ptrdiff_t(3 * i));
    d->scalars[i] = c.scalars[i * k];
  }
  return d;
}

}  // namespace thermomap::gui
