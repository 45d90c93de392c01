#pragma once
// The TSDF's sparse volume (8^3 voxel blocks in a hash), shared by the integration (tsdf.cpp) and the gap
// filling (tsdf_fill.cpp). Private to tm_mapping.
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

namespace thermomap::detail {

constexpr int kB = 8;  // block edge in voxels
constexpr int kBlockVoxels = kB * kB * kB;

struct Block {
  std::array<float, kBlockVoxels> wsdf{};  // sum of weight * signed distance
  std::array<float, kBlockVoxels> w{};     // sum of weights
};

inline std::uint64_t packKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t o = 1 << 20;
  return std::uint64_t((x + o) & 0x1fffff) << 42 | std::uint64_t((y + o) & 0x1fffff) << 21 |
         std::uint64_t((z + o) & 0x1fffff);
}
inline int floorDiv(int a) { return a >= 0 ? a / kB : -((-a + kB - 1) / kB); }

// A sparse volume of 8^3 blocks. Not thread-safe: each worker integrates into its own, merge() sums them.
class Volume {
 public:
  explicit Volume(float voxel) : voxel_(voxel), inv_(1.f / voxel) {}
  float voxel() const { return voxel_; }

  Block* block(int bx, int by, int bz, bool create) {
    const std::uint64_t k = packKey(bx, by, bz);
    if (k == last_key_ && last_) return last_;
    auto it = index_.find(k);
    Block* b = nullptr;
    if (it != index_.end()) {
      b = blocks_[it->second].get();
    } else if (create) {
      index_.emplace(k, blocks_.size());
      coords_.push_back({bx, by, bz});
      blocks_.push_back(std::make_unique<Block>());
      b = blocks_.back().get();
    }
    if (b) {
      last_key_ = k;
      last_ = b;
    }
    return b;
  }
  const Block* find(int bx, int by, int bz) const {
    auto it = index_.find(packKey(bx, by, bz));
    return it == index_.end() ? nullptr : blocks_[it->second].get();
  }
  // Voxel (integer coordinates) -> its slot, or null.
  static int slot(int x, int y, int z, int bx, int by, int bz) {
    return ((x - bx * kB) * kB + (y - by * kB)) * kB + (z - bz * kB);
  }
  void add(int x, int y, int z, float wsdf, float w) {
    const int bx = floorDiv(x), by = floorDiv(y), bz = floorDiv(z);
    Block* b = block(bx, by, bz, true);
    const int s = slot(x, y, z, bx, by, bz);
    b->wsdf[std::size_t(s)] += wsdf;
    b->w[std::size_t(s)] += w;
  }
  // Mean signed distance and weight of a voxel (weight 0 when never updated).
  bool get(int x, int y, int z, float& sdf, float& w) const {
    const int bx = floorDiv(x), by = floorDiv(y), bz = floorDiv(z);
    const Block* b = find(bx, by, bz);
    if (!b) return false;
    const int s = slot(x, y, z, bx, by, bz);
    w = b->w[std::size_t(s)];
    if (w <= 0) return false;
    sdf = b->wsdf[std::size_t(s)] / w;
    return true;
  }
  Block* mutableVoxel(int x, int y, int z, int& s) {
    const int bx = floorDiv(x), by = floorDiv(y), bz = floorDiv(z);
    Block* b = block(bx, by, bz, false);
    if (b) s = slot(x, y, z, bx, by, bz);
    return b;
  }
  void merge(Volume& other) {
    for (std::size_t i = 0; i < other.blocks_.size(); ++i) {
      const auto& c = other.coords_[i];
      Block* b = block(c[0], c[1], c[2], true);
      const Block& o = *other.blocks_[i];
      for (int s = 0; s < kBlockVoxels; ++s) {
        b->wsdf[std::size_t(s)] += o.wsdf[std::size_t(s)];
        b->w[std::size_t(s)] += o.w[std::size_t(s)];
      }
    }
    other.index_.clear();
    other.blocks_.clear();
    other.coords_.clear();
    other.last_ = nullptr;
  }
  std::int64_t indexOf(int bx, int by, int bz) const {
    auto it = index_.find(packKey(bx, by, bz));
    return it == index_.end() ? -1 : std::int64_t(it->second);
  }
  Block& blockAt(std::size_t i) { return *blocks_[i]; }
  std::size_t blockCount() const { return blocks_.size(); }
  const std::array<int, 3>& coords(std::size_t i) const { return coords_[i]; }
  const Block& blockAt(std::size_t i) const { return *blocks_[i]; }
  std::size_t bytes() const { return blocks_.size() * (sizeof(Block) + 64); }
  int toVoxel(float v) const { return int(std::floor(v * inv_)); }

 private:
  float voxel_, inv_;
  std::unordered_map<std::uint64_t, std::size_t> index_;
  std::vector<std::unique_ptr<Block>> blocks_;
  std::vector<std::array<int, 3>> coords_;
  std::uint64_t last_key_ = ~0ull;
  Block* last_ = nullptr;
};

}  // namespace thermomap::detail
