#include "thermomap/tracking/fixed_pattern.h"

#include <algorithm>
#include <cmath>

namespace thermomap {

void FixedPatternEstimator::reset() {
  fpn_.clear();
  w_ = h_ = updates_ = 0;
}

void FixedPatternEstimator::update(const float* image, int width, int height) {
  if (!P_.enabled || width <= 0 || height <= 0) return;
  const std::size_t n = std::size_t(width) * std::size_t(height);
  if (width != w_ || height != h_) {
    w_ = width;
    h_ = height;
    updates_ = 0;
    fpn_.assign(n, 0.f);
  }
  const int r = std::max(1, P_.radius_px);
  hp_.resize(n);
  // Horizontal box sums (clamped at the borders), then vertical ones over those: the local mean.
  // Sums of up to (2r+1)^2 count values stay exact in float for r <= 7.
  for (int y = 0; y < height; ++y) {
    const float* in = image + std::size_t(y) * width;
    float* out = hp_.data() + std::size_t(y) * width;
    float s = 0;
    for (int x = 0; x <= std::min(r, width - 1); ++x) s += in[x];
    for (int x = 0; x < width; ++x) {
      out[x] = s;
      const int add = x + r + 1, sub = x - r;
      if (add < width) s += in[add];
      if (sub >= 0) s -= in[sub];
    }
  }
  col_.assign(std::size_t(width), 0.0);
  // Vertical pass, sliding down the columns; hp_ is overwritten with (image - mean) one row behind the window.
  std::vector<float>& hsum = hp_;
  ring_.resize(std::size_t(width) * std::size_t(2 * r + 1));
  std::vector<float>& ring = ring_;
  for (int y = 0; y <= std::min(r, height - 1); ++y)
    for (int x = 0; x < width; ++x) col_[std::size_t(x)] += hsum[std::size_t(y) * width + x];
  const auto cnt = [&](int c, int len) { return float(std::min(c + r, len - 1) - std::max(c - r, 0) + 1); };
  for (int y = 0; y < height; ++y) {
    const float cy = cnt(y, height);
    // Keep row y's horizontal sums before it is overwritten (it leaves the window r rows later).
    float* keep = ring.data() + std::size_t(y % (2 * r + 1)) * width;
    std::copy(hsum.begin() + std::ptrdiff_t(std::size_t(y) * width),
              hsum.begin() + std::ptrdiff_t(std::size_t(y + 1) * width), keep);
    const float* in = image + std::size_t(y) * width;
    float* out = hp_.data() + std::size_t(y) * width;
    for (int x = 0; x < width; ++x) out[x] = in[x] - float(col_[std::size_t(x)]) / (cnt(x, width) * cy);
    const int add = y + r + 1, sub = y - r;
    if (add < height)
      for (int x = 0; x < width; ++x) col_[std::size_t(x)] += hsum[std::size_t(add) * width + x];
    if (sub >= 0) {
      const float* old = ring.data() + std::size_t(sub % (2 * r + 1)) * width;
      for (int x = 0; x < width; ++x) col_[std::size_t(x)] -= old[x];
    }
  }
  // Robust scale of the high-pass image (a sparse sample): scene edges beyond clamp_sigmas are clipped, so a
  // strong edge passing over a pixel cannot imprint itself on the estimate.
  std::vector<float> s;
  s.reserve(n / 7 + 1);
  for (std::size_t i = 0; i < n; i += 7) s.push_back(std::abs(hp_[i]));
  std::nth_element(s.begin(), s.begin() + std::ptrdiff_t(s.size() / 2), s.end());
  const float sigma = std::max(1.4826f * s[s.size() / 2], 1e-3f);
  const float c = float(P_.clamp_sigmas) * sigma;
  const float alpha = float(std::max(1.0 / double(updates_ + 1), 1.0 / std::max(P_.time_constant_frames, 1.0)));
  for (std::size_t i = 0; i < n; ++i) {
    const float v = std::clamp(hp_[i], -c, c);
    fpn_[i] += alpha * (v - fpn_[i]);
  }
  ++updates_;
}

void FixedPatternEstimator::apply(float* image, int width, int height) const {
  if (!ready() || width != w_ || height != h_) return;
  const std::size_t n = std::size_t(width) * std::size_t(height);
  for (std::size_t i = 0; i < n; ++i) image[i] -= fpn_[i];
}

}  // namespace thermomap
