#include "thermomap/loop/thermal_orb.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace thermomap {

std::vector<std::uint8_t> thermalTo8bit(const ThermalFrame& f, const Radiometry& radiometry, double lo_c,
                                        double hi_c) {
  if (f.empty() || f.width <= 0 || f.height <= 0) throw InputError("thermal ORB: empty frame");
  if (!(hi_c > lo_c)) throw InputError("thermal ORB: temperature range max must exceed min");
  std::vector<float> k(f.counts.size());
  radiometry.countsToKelvin(f.counts.data(), k.data(), k.size());
  const float lo = float(lo_c + kZeroCelsiusK), scale = float(255.0 / (hi_c - lo_c));
  std::vector<std::uint8_t> g(k.size());
  for (std::size_t i = 0; i < k.size(); ++i) {
    const float v = std::isfinite(k[i]) ? (k[i] - lo) * scale : 0.f;
    g[i] = std::uint8_t(std::clamp(v + 0.5f, 0.f, 255.f));
  }
  return g;
}

ThermalFeatures extractThermalOrb(const ThermalFrame& f, const Radiometry& radiometry, const ThermalOrbParams& p) {
  auto grey = thermalTo8bit(f, radiometry, p.min_celsius, p.max_celsius);
  cv::Mat img(f.height, f.width, CV_8UC1, grey.data());
  auto orb = cv::ORB::create(p.max_features, float(p.scale_factor), p.levels, p.edge_threshold, 0, 2,
                             cv::ORB::HARRIS_SCORE, 31, p.fast_threshold);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  orb->detectAndCompute(img, cv::noArray(), kps, desc);
  ThermalFeatures out;
  for (int i = 0; i < desc.rows; ++i) {
    out.x.push_back(kps[std::size_t(i)].pt.x);
    out.y.push_back(kps[std::size_t(i)].pt.y);
    out.descriptors.push_back(BinaryDescriptor::fromBytes(desc.ptr<std::uint8_t>(i)));
  }
  return out;
}

}  // namespace thermomap
