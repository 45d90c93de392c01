#include "thermomap/geometry/image.h"

#include <algorithm>

namespace thermomap {

float ImageF::bilinear(float x, float y) const {
  const int x0 = int(x), y0 = int(y);
  const float ax = x - float(x0), ay = y - float(y0);
  const float* r0 = data.data() + std::size_t(y0) * width + x0;
  const float* r1 = r0 + width;
  const float top = r0[0] + ax * (r0[1] - r0[0]);
  const float bottom = r1[0] + ax * (r1[1] - r1[0]);
  return top + ay * (bottom - top);
}

ImageF ImageF::fromCounts(const uint16_t* counts, int w, int h) {
  ImageF img(w, h);
  const std::size_t n = img.data.size();
  float* __restrict out = img.data.data();
  for (std::size_t i = 0; i < n; ++i) out[i] = float(counts[i]);
  return img;
}

ImageF downsample2x2(const ImageF& src) {
  const int w = src.width / 2, h = src.height / 2;
  ImageF dst(w, h);
  for (int y = 0; y < h; ++y) {
    const float* __restrict r0 = src.data.data() + std::size_t(2 * y) * src.width;
    const float* __restrict r1 = r0 + src.width;
    float* __restrict out = dst.data.data() + std::size_t(y) * w;
    for (int x = 0; x < w; ++x) out[x] = 0.25f * ((r0[2 * x] + r0[2 * x + 1]) + (r1[2 * x] + r1[2 * x + 1]));
  }
  return dst;
}

void gradients(const ImageF& img, ImageF& gx, ImageF& gy) {
  const int w = img.width, h = img.height;
  gx = ImageF(w, h, 0.f);
  gy = ImageF(w, h, 0.f);
  if (w < 3 || h < 3) return;
  for (int y = 1; y < h - 1; ++y) {
    const float* __restrict up = img.data.data() + std::size_t(y - 1) * w;
    const float* __restrict mid = up + w;
    const float* __restrict down = mid + w;
    float* __restrict ox = gx.data.data() + std::size_t(y) * w;
    float* __restrict oy = gy.data.data() + std::size_t(y) * w;
    for (int x = 1; x < w - 1; ++x) {
      ox[x] = 0.5f * (mid[x + 1] - mid[x - 1]);
      oy[x] = 0.5f * (down[x] - up[x]);
    }
  }
}

Pyramid Pyramid::build(const ImageF& base, int num_levels, bool with_gradients) {
  Pyramid p;
  num_levels = std::max(num_levels, 1);
  p.levels.reserve(num_levels);
  p.levels.push_back(base);
  // Stop early rather than produce empty levels from a small base image.
  while (int(p.levels.size()) < num_levels && p.levels.back().width >= 2 && p.levels.back().height >= 2)
    p.levels.push_back(downsample2x2(p.levels.back()));
  if (with_gradients) {
    p.gx.resize(p.levels.size());
    p.gy.resize(p.levels.size());
    for (std::size_t l = 0; l < p.levels.size(); ++l) gradients(p.levels[l], p.gx[l], p.gy[l]);
  }
  return p;
}

}  // namespace thermomap
