#include "thermomap/tracking/tracking_frame.h"

#include <algorithm>
#include <cstdlib>

namespace thermomap {

TrackingFrame TrackingFrame::build(const ThermalFramePtr& frame, int levels) {
  TrackingFrame f;
  f.raw = frame;
  f.stamp_ns = frame->stamp_ns;
  f.index = frame->index;
  f.pyramid = Pyramid::build(ImageF::fromCounts(frame->counts.data(), frame->width, frame->height), levels, false);
  return f;
}

void TrackingFrame::assign(const ThermalFramePtr& frame, int levels, FixedPatternEstimator* fpn, bool update_fpn) {
  raw = frame;
  stamp_ns = frame->stamp_ns;
  index = frame->index;
  // Reserve first: rebuild() resizes `levels`, which must not move the base image it reads from.
  pyramid.levels.reserve(std::size_t(std::max(levels, 1)));
  if (pyramid.levels.empty()) pyramid.levels.resize(1);
  ImageF& base = pyramid.levels[0];
  base.width = frame->width;
  base.height = frame->height;
  base.data.resize(frame->counts.size());
  const std::uint16_t* __restrict in = frame->counts.data();
  float* __restrict out = base.data.data();
  for (std::size_t i = 0, n = frame->counts.size(); i < n; ++i) out[i] = float(in[i]);
  if (fpn) {
    if (update_fpn) fpn->update(out, base.width, base.height);
    fpn->apply(out, base.width, base.height);
  }
  pyramid.rebuild(base, levels, false);
}

void TrackingFrame::ensureGradients() {
  if (hasGradients()) return;
  pyramid.gx.resize(pyramid.levels.size());
  pyramid.gy.resize(pyramid.levels.size());
  for (std::size_t l = 0; l < pyramid.levels.size(); ++l) gradients(pyramid.levels[l], pyramid.gx[l], pyramid.gy[l]);
}

double meanAbsFrameDifference(const ThermalFrame& a, const ThermalFrame& b, int step) {
  if (a.width != b.width || a.height != b.height || a.counts.size() != b.counts.size() || a.counts.empty())
    return 1e30;
  std::uint64_t acc = 0, n = 0;
  for (int y = 0; y < a.height; y += step) {
    const std::uint16_t* ra = a.counts.data() + std::size_t(y) * a.width;
    const std::uint16_t* rb = b.counts.data() + std::size_t(y) * b.width;
    for (int x = 0; x < a.width; x += step) {
      acc += std::uint64_t(std::abs(int(ra[x]) - int(rb[x])));
      ++n;
    }
  }
  return n ? double(acc) / double(n) : 0.0;
}

}  // namespace thermomap
