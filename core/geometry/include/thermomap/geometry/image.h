#pragma once
// Float images, 2x2-mean pyramids and gradients for direct alignment on raw thermal counts.
#include <cstdint>
#include <vector>

namespace thermomap {

struct ImageF {
  int width = 0, height = 0;
  std::vector<float> data;  // row-major, width * height

  ImageF() = default;
  ImageF(int w, int h, float v = 0.f) : width(w), height(h), data(std::size_t(w) * h, v) {}
  float& at(int x, int y) { return data[std::size_t(y) * width + x]; }
  float at(int x, int y) const { return data[std::size_t(y) * width + x]; }
  bool empty() const { return data.empty(); }
  // Bilinear sample; caller guarantees 0 <= x < width-1, 0 <= y < height-1.
  float bilinear(float x, float y) const;
  static ImageF fromCounts(const uint16_t* counts, int w, int h);
};

// Half resolution by 2x2 mean (odd trailing row/column dropped).
ImageF downsample2x2(const ImageF& src);
// The same into dst, reusing its storage when the size already matches (src and dst must differ).
void downsample2x2(const ImageF& src, ImageF& dst);

// Central-difference gradients, (I(x+1) - I(x-1)) / 2; zero on the one-pixel frame of the image.
// gx and gy keep their storage when already of the right size; they must not alias img.
void gradients(const ImageF& img, ImageF& gx, ImageF& gy);

struct Pyramid {
  std::vector<ImageF> levels;  // level 0 = full resolution
  std::vector<ImageF> gx, gy;  // per-level gradients (filled when requested)
  // Fewer than num_levels levels when the image gets smaller than 2x2 first.
  static Pyramid build(const ImageF& base, int num_levels, bool with_gradients = true);
  // As build, into this pyramid's existing storage: per-frame tracking avoids ~5 MB of fresh
  // allocations (and their page faults) per 640x512 frame.
  void rebuild(const ImageF& base, int num_levels, bool with_gradients = true);
};

}  // namespace thermomap
