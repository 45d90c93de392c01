#include "thermomap/geometry/image.h"

#include <algorithm>

namespace thermomap {

namespace {

// Resize without touching the pixels when the size already matches (every caller overwrites all).
void reshape(ImageF& img, int w, int h) {
  img.width = w;
  img.height = h;
  img.data.resize(std::size_t(w) * std::size_t(h));
}

}  // namespace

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

void downsample2x2(const ImageF& src, ImageF& dst) {
  const int w = src.width / 2, h = src.height / 2;
  reshape(dst, w, h);
  for (int y = 0; y < h; ++y) {
    const float* __restrict r0 = src.data.data() + std::size_t(2 * y) * src.width;
    const float* __restrict r1 = r0 + src.width;
    float* __restrict out = dst.data.data() + std::size_t(y) * w;
    for (int x = 0; x < w; ++x) out[x] = 0.25f * ((r0[2 * x] + r0[2 * x + 1]) + (r1[2 * x] + r1[2 * x + 1]));
  }
}

ImageF downsample2x2(const ImageF& src) {
  ImageF dst;
  downsample2x2(src, dst);
  return dst;
}

void gradients(const ImageF& img, ImageF& gx, ImageF& gy) {
  const int w = img.width, h = img.height;
  reshape(gx, w, h);
  reshape(gy, w, h);
  if (w < 3 || h < 3) {
    std::fill(gx.data.begin(), gx.data.end(), 0.f);
    std::fill(gy.data.begin(), gy.data.end(), 0.f);
    return;
  }
  std::fill_n(gx.data.begin(), w, 0.f);
  std::fill_n(gy.data.begin(), w, 0.f);
  std::fill_n(gx.data.end() - w, w, 0.f);
  std::fill_n(gy.data.end() - w, w, 0.f);
  for (int y = 1; y < h - 1; ++y) {
    const float* __restrict up = img.data.data() + std::size_t(y - 1) * w;
    const float* __restrict mid = up + w;
    const float* __restrict down = mid + w;
    float* __restrict ox = gx.data.data() + std::size_t(y) * w;
    float* __restrict oy = gy.data.data() + std::size_t(y) * w;
    ox[0] = oy[0] = ox[w - 1] = oy[w - 1] = 0.f;
    for (int x = 1; x < w - 1; ++x) {
      ox[x] = 0.5f * (mid[x + 1] - mid[x - 1]);
      oy[x] = 0.5f * (down[x] - up[x]);
    }
  }
}

void Pyramid::rebuild(const ImageF& base, int num_levels, bool with_gradients) {
  num_levels = std::max(num_levels, 1);
  // Stop early rather than produce empty levels from a small base image.
  int n = 1;
  for (int w = base.width, h = base.height; n < num_levels && w >= 2 && h >= 2; ++n) {
    w /= 2;
    h /= 2;
  }
  levels.resize(n);
  if (&levels[0] != &base) levels[0] = base;  // vector assignment reuses capacity
  for (int l = 1; l < n; ++l) downsample2x2(levels[l - 1], levels[l]);
  if (with_gradients) {
    gx.resize(n);
    gy.resize(n);
    for (int l = 0; l < n; ++l) gradients(levels[l], gx[l], gy[l]);
  } else {
    gx.clear();
    gy.clear();
  }
}

Pyramid Pyramid::build(const ImageF& base, int num_levels, bool with_gradients) {
  Pyramid p;
  p.rebuild(base, num_levels, with_gradients);
  return p;
}

}  // namespace thermomap
