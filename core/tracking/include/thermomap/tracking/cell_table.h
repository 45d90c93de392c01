#pragma once
// An open-addressing hash table from a voxel key to a 32-bit value, for the local LiDAR map's grids.
//
// The keys are the packed voxel coordinates of nearest_plane_map.cpp / joint_alignment.cpp (three 21-bit fields,
// x << 42 | y << 21 | z, so never negative). std::unordered_map allocated one node per voxel and hashed by the key itself (a modulo
// by a prime): building a local map from ten VLP-16 sweeps spent more time in its allocator and lookups than in
// the geometry, and the per-frame nearest-neighbour queries were mostly bucket walks (docs/tracking-speed.md, session 10).
#include <array>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace thermomap {

// floor(x) as an integer, for the voxel keys: the same value as std::int64_t(std::floor(x)) for every float
// (NaN included, on x86-64), without the libm call that baseline x86-64 (no SSE4.1 `roundss`) makes for
// std::floor. The local map's builds computed several million keys per keyframe (docs/tracking-speed.md, session 11).
inline std::int64_t floorToInt(float x) {
  const std::int64_t i = std::int64_t(x);  // truncated; out of range and NaN give INT64_MIN, as std::floor's cast
  // Without branches: a coordinate's sign is as good as random, and its branch mispredicted.
  return i - std::int64_t((x < float(i)) & (i != std::numeric_limits<std::int64_t>::min()));
}

// The slot of a voxel key in a table of mask + 1 slots. The keys of one brick of 4x4x4 voxels share a run of 64
// slots (the brick hashed, the voxel's place in it appended): a sweep's points in firing order, and the queries of
// an association, visit neighbouring voxels one after another, whose slots are then mostly in cache. Scattered
// over the whole table, nearly every lookup of a map build was a cache miss (docs/tracking-speed.md, session 11).
inline std::size_t cellSlot(std::int64_t key, std::size_t mask) {
  constexpr std::uint64_t kLow = (3ull << 42) | (3ull << 21) | 3ull;
  const std::uint64_t u = std::uint64_t(key);
  std::uint64_t k = u & ~kLow;
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  const std::uint64_t local = ((u >> 38) & 0x30) | ((u >> 19) & 0xC) | (u & 3);
  return std::size_t((k << 6) | local) & mask;
}

template <class V>
class BasicCellTable {
 public:
  // Empties the table, sized for about `expected` keys (it grows past that).
  void reset(std::size_t expected) {
    std::size_t cap = 16;
    while (cap < 2 * expected + 2) cap <<= 1;
    slots_.assign(cap, Slot{});
    mask_ = cap - 1;
    size_ = 0;
  }
  // The value stored at `key`, or `value` stored there now; second: whether it was inserted.
  std::pair<V*, bool> emplace(std::int64_t key, V value) {
    if (slots_.empty() || 2 * (size_ + 1) > slots_.size()) grow();
    std::size_t i = slot(key);
    while (slots_[i].key != kEmpty) {
      if (slots_[i].key == key) return {&slots_[i].value, false};
      i = (i + 1) & mask_;
    }
    slots_[i].key = key;
    slots_[i].value = value;
    ++size_;
    return {&slots_[i].value, true};
  }
  const V* find(std::int64_t key) const {
    if (slots_.empty()) return nullptr;
    for (std::size_t i = slot(key);; i = (i + 1) & mask_) {
      if (slots_[i].key == key) return &slots_[i].value;
      if (slots_[i].key == kEmpty) return nullptr;
    }
  }
  // Starts loading the slot of `key` into the cache: a loop over many keys prefetches a few keys ahead, so that
  // its cache misses overlap instead of following one another.
  void prefetch(std::int64_t key) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[slot(key)]);
  }
  std::size_t size() const { return size_; }
  // f(key, value) for every stored key.
  template <class F>
  void forEach(F&& f) const {
    for (const Slot& s : slots_)
      if (s.key != kEmpty) f(s.key, s.value);
  }

 private:
  static constexpr std::int64_t kEmpty = -1;
  struct Slot {
    std::int64_t key = kEmpty;
    V value{};
  };
  std::size_t slot(std::int64_t key) const { return cellSlot(key, mask_); }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    reset(old.empty() ? 8 : old.size());
    for (const Slot& s : old)
      if (s.key != kEmpty) emplace(s.key, s.value);
  }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0, size_ = 0;
};

using CellTable = BasicCellTable<std::uint32_t>;

// A set of voxel keys, as a CellTable without the values: half the memory, for the map's thinning, which only
// asks whether a voxel has a point yet (~100 k voxels per map build: 2 MB of slots instead of 4). reset() keeps
// the slots' memory, so a set kept by a thread across builds is not fresh pages each time.
class CellSet {
 public:
  void reset(std::size_t expected) {
    std::size_t cap = 16;
    while (cap < 2 * expected + 2) cap <<= 1;
    slots_.assign(cap, kEmpty);
    mask_ = cap - 1;
    size_ = 0;
  }
  // Whether `key` was new (and is now in the set).
  bool insert(std::int64_t key) {
    if (slots_.empty() || 2 * (size_ + 1) > slots_.size()) grow();
    std::size_t i = cellSlot(key, mask_);
    while (slots_[i] != kEmpty) {
      if (slots_[i] == key) return false;
      i = (i + 1) & mask_;
    }
    slots_[i] = key;
    ++size_;
    return true;
  }
  void prefetch(std::int64_t key) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[cellSlot(key, mask_)]);
  }
  std::size_t size() const { return size_; }

 private:
  static constexpr std::int64_t kEmpty = -1;
  void grow() {
    std::vector<std::int64_t> old = std::move(slots_);
    reset(old.empty() ? 8 : old.size());
    for (std::int64_t k : old)
      if (k != kEmpty) insert(k);
  }
  std::vector<std::int64_t> slots_;
  std::size_t mask_ = 0, size_ = 0;
};

// The last keys looked up in a CellTable and their values, direct-mapped by a few bits of the key: a sweep's
// points in firing order fall into the voxel of a point a few firings before (the same ring, the next column)
// far more often than not, and this finds it without touching the table. Exact: a key is remembered only
// once the table has it, with the value the table has.
class RecentCells {
 public:
  RecentCells() { keys_.fill(-1); }
  const std::uint32_t* find(std::int64_t key) const {
    const std::size_t h = slot(key);
    return keys_[h] == key ? &values_[h] : nullptr;
  }
  void remember(std::int64_t key, std::uint32_t value) {
    const std::size_t h = slot(key);
    keys_[h] = key;
    values_[h] = value;
  }

 private:
  static constexpr std::size_t kSize = 1024;
  static std::size_t slot(std::int64_t key) {
    const std::uint64_t u = std::uint64_t(key);
    return std::size_t(u ^ (u >> 19) ^ (u >> 38)) & (kSize - 1);
  }
  std::array<std::int64_t, kSize> keys_;
  std::array<std::uint32_t, kSize> values_{};
};

}  // namespace thermomap
