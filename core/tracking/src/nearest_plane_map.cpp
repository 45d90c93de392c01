#include "thermomap/tracking/nearest_plane_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>

namespace thermomap {

namespace {

std::int64_t key3(std::int64_t x, std::int64_t y, std::int64_t z) {
  return ((x & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (z & 0x1FFFFF);
}

std::int64_t keyOf(const Eigen::Vector3f& p, float inv) {
  return key3(floorToInt(p.x() * inv), floorToInt(p.y() * inv),
              floorToInt(p.z() * inv));
}

// The matching blocks' storage of maps that are gone, for the next maps (8 entries per map point, ~5 MB per
// campus map, one map per keyframe: fresh pages each time were a sixth of a run's page faults).
// Never destroyed: a map may outlive the statics (one held until exit).
struct EntryPool {
  std::mutex mutex;
  std::vector<std::shared_ptr<void>> kept;
};
EntryPool& entryPool() {
  static EntryPool* pool = new EntryPool;
  return *pool;
}

}  // namespace

NearestPlaneMap::~NearestPlaneMap() {
  if (entries_.capacity() == 0) return;
  auto kept = std::make_shared<std::vector<Entry>>(std::move(entries_));
  kept->clear();
  EntryPool& pool = entryPool();
  std::lock_guard<std::mutex> lock(pool.mutex);
  pool.kept.push_back(std::move(kept));
  if (pool.kept.size() > 2) {  // the two largest kept
    auto capacity = [](const std::shared_ptr<void>& v) {
      return static_cast<std::vector<Entry>*>(v.get())->capacity();
    };
    pool.kept.erase(std::min_element(pool.kept.begin(), pool.kept.end(),
                                     [&](const auto& a, const auto& b) { return capacity(a) < capacity(b); }));
  }
}

void NearestPlaneMap::Grid::build(const std::vector<Eigen::Vector3f>& pts, float cell_m) {
  cell = cell_m;
  inv = 1.f / cell_m;
  std::vector<std::int64_t> keys(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) keys[i] = keyOf(pts[i], inv);
  order.resize(pts.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  spans.clear();
  cells.reset(pts.size() / 4 + 16);
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && keys[order[j]] == keys[order[i]]) ++j;
    cells.emplace(keys[order[i]], std::uint32_t(spans.size()));
    spans.emplace_back(std::uint32_t(i), std::uint32_t(j));
    i = j;
  }
}

template <class F>
void NearestPlaneMap::Grid::near(const Eigen::Vector3f& p, F&& f) const {
  // The 2x2x2 block of cells whose centre is nearest p: it contains the ball of radius cell / 2 about p.
  std::int64_t lo[3];
  for (int a = 0; a < 3; ++a) lo[a] = floorToInt(p[a] * inv - 0.5f);
  for (std::int64_t x = lo[0]; x <= lo[0] + 1; ++x)
    for (std::int64_t y = lo[1]; y <= lo[1] + 1; ++y)
      for (std::int64_t z = lo[2]; z <= lo[2] + 1; ++z) {
        const std::uint32_t* s = cells.find(key3(x, y, z));
        if (!s) continue;
        const auto& r = spans[*s];
        for (std::uint32_t k = r.first; k < r.second; ++k) f(order[k]);
      }
}

NearestPlaneMap::NearestPlaneMap(const CameraPoints& points, const NearestMapParams& params) : P_(params) {
  // Centroid per voxel (as Open3D's voxel_down_sample).
  {
    const float inv = float(1.0 / std::max(P_.voxel_m, 1e-3));
    CellTable slot;
    RecentCells recent;
    slot.reset(points.size() / 2 + 16);
    std::vector<Eigen::Vector3f> sum;
    std::vector<int> count;
    sum.reserve(points.size() / 2 + 16);
    count.reserve(points.size() / 2 + 16);
    for (std::size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3f& p = points[k];
      if (k + 8 < points.size()) slot.prefetch(keyOf(points[k + 8], inv));
      if (!p.allFinite()) continue;
      const std::int64_t key = keyOf(p, inv);
      if (const std::uint32_t* r = recent.find(key)) {  // the voxel of a point a few before
        sum[*r] += p;
        ++count[*r];
        continue;
      }
      auto [v, fresh] = slot.emplace(key, std::uint32_t(sum.size()));
      recent.remember(key, *v);
      if (fresh) {
        sum.push_back(p);
        count.push_back(1);
      } else {
        sum[*v] += p;
        ++count[*v];
      }
    }
    down_.resize(sum.size());
    for (std::size_t i = 0; i < sum.size(); ++i) down_[i] = sum[i] / float(count[i]);
  }
  // Normals from the nearest neighbours within the normal radius, computed when a query first reaches a point:
  // building them all took most of the local map's time (docs/tracking-speed.md, session 10).
  wide_.build(down_, float(2 * P_.normal_radius_m));
  for (auto* c : {&wide_x_, &wide_y_, &wide_z_}) c->resize(down_.size());
  for (std::size_t k = 0; k < down_.size(); ++k) {
    const Eigen::Vector3f& q = down_[wide_.order[k]];
    wide_x_[k] = q.x();
    wide_y_[k] = q.y();
    wide_z_[k] = q.z();
  }
  state_ = std::make_unique<std::atomic<std::uint8_t>[]>(down_.size());
  for (std::size_t i = 0; i < down_.size(); ++i) state_[i].store(kUnknown, std::memory_order_relaxed);
  nrm_.assign(down_.size(), Eigen::Vector3f::Zero());
  // The matching blocks, by counting: block B holds cells B + o, o in {0, 1}^3, visited in the order of
  // `Grid::near` (x outer, z inner), each cell's points in key order.
  inv_match_ = 1.f / float(2 * P_.radius_m);  // as Grid::build computes it (a cell edge must fall where it did)
  const std::size_t n = down_.size();
  std::vector<std::int64_t> cx(n), cy(n), cz(n), key(n);
  for (std::size_t i = 0; i < n; ++i) {
    cx[i] = floorToInt(down_[i].x() * inv_match_);
    cy[i] = floorToInt(down_[i].y() * inv_match_);
    cz[i] = floorToInt(down_[i].z() * inv_match_);
    key[i] = key3(cx[i], cy[i], cz[i]);
  }
  // By key, ties by index (a stable sort by key; sorting the pairs themselves reads them contiguously).
  std::vector<std::uint32_t> order(n);
  {
    std::vector<std::pair<std::int64_t, std::uint32_t>> by_key(n);
    for (std::size_t i = 0; i < n; ++i) by_key[i] = {key[i], std::uint32_t(i)};
    std::sort(by_key.begin(), by_key.end());
    for (std::size_t k = 0; k < n; ++k) order[k] = by_key[k].second;
  }
  // The occupied cells: runs of `order` with one key (a cell holds several points: one lookup per cell and
  // offset instead of one per point and offset, the same blocks in the same order).
  std::vector<std::uint32_t> run_begin;
  run_begin.reserve(n / 2 + 1);
  for (std::size_t k = 0; k < n; ++k)
    if (k == 0 || key[order[k]] != key[order[k - 1]]) run_begin.push_back(std::uint32_t(k));
  const std::size_t m = run_begin.size();
  run_begin.push_back(std::uint32_t(n));
  // First the block index of each (cell, offset), then the blocks' spans in entries_.
  CellTable index;
  index.reset(4 * m + 16);
  std::vector<std::uint32_t> block_of(8 * m), count;
  count.reserve(4 * m + 16);
  for (int o = 0; o < 8; ++o) {
    const int ox = o >> 2, oy = (o >> 1) & 1, oz = o & 1;
    auto keyAt = [&](std::size_t r) {
      const std::uint32_t i = order[run_begin[r]];
      return key3(cx[i] - ox, cy[i] - oy, cz[i] - oz);
    };
    for (std::size_t r = 0; r < m; ++r) {
      if (r + 8 < m) index.prefetch(keyAt(r + 8));
      auto [b, fresh] = index.emplace(keyAt(r), std::uint32_t(count.size()));
      if (fresh) count.push_back(0);
      count[*b] += run_begin[r + 1] - run_begin[r];
      block_of[std::size_t(o) * m + r] = *b;
    }
  }
  std::vector<std::uint32_t> begin(count.size() + 1, 0);
  for (std::size_t b = 0; b < count.size(); ++b) begin[b + 1] = begin[b] + count[b];
  std::vector<std::uint32_t> cursor(begin.begin(), begin.end() - 1);
  {
    EntryPool& pool = entryPool();
    std::lock_guard<std::mutex> lock(pool.mutex);
    for (auto it = pool.kept.begin(); it != pool.kept.end(); ++it) {
      auto& v = *static_cast<std::vector<Entry>*>(it->get());
      if (v.capacity() >= 8 * n) {
        entries_ = std::move(v);
        pool.kept.erase(it);
        break;
      }
    }
  }
  if (entries_.capacity() < 8 * n) entries_.reserve(8 * n + n);  // room for a slightly larger next map
  entries_.resize(8 * n);
  for (int o = 0; o < 8; ++o)
    for (std::size_t r = 0; r < m; ++r) {
      std::uint32_t& c = cursor[block_of[std::size_t(o) * m + r]];
      for (std::uint32_t k = run_begin[r]; k < run_begin[r + 1]; ++k) {
        const std::uint32_t i = order[k];
        entries_[c++] = Entry{down_[i], i};
      }
    }
  blocks_ = BasicCellTable<std::pair<std::uint32_t, std::uint32_t>>();
  blocks_.reset(count.size());
  index.forEach([&](std::int64_t key, std::uint32_t b) { blocks_.emplace(key, {begin[b], begin[b + 1]}); });
}

const NearestPlaneMap::Entry* NearestPlaneMap::nearestCandidate(const Entry* first, const Entry* last,
                                                                const Eigen::Vector3f& p,
                                                                const std::vector<std::uint32_t>& none) const {
  float best = float(P_.radius_m * P_.radius_m);
  const Entry* be = nullptr;
  for (const Entry* e = first; e != last; ++e) {
    const float d2 = (e->p - p).squaredNorm();
    if (d2 < best && state_[e->i].load(std::memory_order_relaxed) != kNone &&
        (none.empty() || std::find(none.begin(), none.end(), e->i) == none.end())) {
      best = d2;
      be = e;
    }
  }
  return be;
}

std::size_t NearestPlaneMap::computeNormalsAhead(const std::vector<Eigen::Vector3f>& points,
                                                 const std::atomic<bool>* stop) const {
  NormalScratch scratch;
  std::vector<std::uint32_t> none;
  std::size_t computed = 0;
  // From the last point back: the matching thread goes through the same points from the first on, so the two
  // meet about halfway instead of reaching the same points together.
  for (std::size_t k = points.size(); k-- > 0;) {
    if (stop && (k & 15) == 0 && stop->load(std::memory_order_relaxed)) break;
    const Eigen::Vector3f& p = points[k];
    const auto* r = blocks_.find(blockKey(p));
    if (!r) continue;
    // match's search: the nearest point within radius_m whose normal is not known to be missing.
    none.clear();
    for (;;) {
      const Entry* e = nearestCandidate(entries_.data() + r->first, entries_.data() + r->second, p, none);
      if (!e) break;
      const std::uint32_t i = e->i;
      std::uint8_t s = kUnknown;  // known already, or being computed by the matching thread: done here
      if (!state_[i].compare_exchange_strong(s, kBusy, std::memory_order_acq_rel)) {
        if (s == kNone) {
          none.push_back(i);
          continue;
        }
        break;
      }
      Eigen::Vector3f n;
      const bool has = computeNormal(i, scratch, n);
      if (has) nrm_[i] = n;
      state_[i].store(has ? kHas : kNone, std::memory_order_release);
      ++computed;
      if (has) break;
      none.push_back(i);  // as match does: the next nearest
    }
  }
  return computed;
}

std::int64_t NearestPlaneMap::blockKey(const Eigen::Vector3f& p) const {
  return key3(floorToInt(p.x() * inv_match_ - 0.5f), floorToInt(p.y() * inv_match_ - 0.5f),
              floorToInt(p.z() * inv_match_ - 0.5f));
}

void NearestPlaneMap::prefetch(const Eigen::Vector3d& p, int stage) const {
  const std::int64_t key = blockKey(p.cast<float>());
  if (stage == 0) {
    blocks_.prefetch(key);
  } else if (const auto* r = blocks_.find(key)) {
    // The block's first lines (a block is ~10 lines; the hardware prefetcher takes the rest once they are read).
    const char* b = reinterpret_cast<const char*>(entries_.data() + r->first);
    const char* e = reinterpret_cast<const char*>(entries_.data() + r->second);
    for (int k = 0; k < 4 && b < e; ++k, b += 64) __builtin_prefetch(b);
  }
}

bool NearestPlaneMap::normalOf(std::uint32_t i, NormalScratch& scratch, Eigen::Vector3f& normal) const {
  std::uint8_t s = state_[i].load(std::memory_order_acquire);
  if (s == kUnknown && state_[i].compare_exchange_strong(s, kBusy, std::memory_order_acq_rel)) {
    const bool has = computeNormal(i, scratch, normal);
    if (has) nrm_[i] = normal;
    state_[i].store(has ? kHas : kNone, std::memory_order_release);
    return has;
  }
  if (s == kHas) normal = nrm_[i];
  if (s != kBusy) return s == kHas;
  // Being computed by the other thread: computed here too, not waited for (on a busy machine the other thread
  // may be descheduled for milliseconds), and not stored. The same function of the same points: the same normal.
  return computeNormal(i, scratch, normal);
}

bool NearestPlaneMap::computeNormal(std::uint32_t i, NormalScratch& scratch, Eigen::Vector3f& normal) const {
  auto& cand = scratch.cand;
  auto& kept = scratch.kept;
  auto& d2buf = scratch.d2;
  const Eigen::Vector3f p = down_[i];
  const float rn = float(P_.normal_radius_m);
  const std::size_t k_max = std::size_t(std::max(P_.normal_max_nn, 3));
  std::size_t nk = 0;
  // wide_.near's cells and points in the same order, read from the contiguous copy.
  std::int64_t lo[3];
  for (int a = 0; a < 3; ++a) lo[a] = floorToInt(p[a] * wide_.inv - 0.5f);
  for (std::int64_t x = lo[0]; x <= lo[0] + 1; ++x)
    for (std::int64_t y = lo[1]; y <= lo[1] + 1; ++y)
      for (std::int64_t z = lo[2]; z <= lo[2] + 1; ++z) {
        const std::uint32_t* s = wide_.cells.find(key3(x, y, z));
        if (!s) continue;
        const auto& r = wide_.spans[*s];
        // The squared distances first, in a loop the compiler vectorises (the same operations in the same
        // order as (q - p).squaredNorm(): the same floats), then the positions within the radius, in the cell's
        // order (written for every point, kept for those within: no branch to mispredict).
        const std::size_t len = r.second - r.first;
        if (d2buf.size() < len) d2buf.resize(len);
        if (kept.size() < nk + len) kept.resize(nk + len);
        using Row = Eigen::Map<const Eigen::ArrayXf>;
        const Eigen::Index nl = Eigen::Index(len);
        Eigen::Map<Eigen::ArrayXf>(d2buf.data(), nl) = (Row(wide_x_.data() + r.first, nl) - p.x()).square() +
                                                     (Row(wide_y_.data() + r.first, nl) - p.y()).square() +
                                                     (Row(wide_z_.data() + r.first, nl) - p.z()).square();
        const float* d2 = d2buf.data();
        std::pair<float, std::uint32_t>* out = kept.data();
        for (std::size_t j = 0; j < len; ++j) {
          out[nk] = {d2[j], std::uint32_t(r.first + j)};
          nk += d2[j] <= rn * rn;
        }
      }
  if (nk < 3) return false;
  if (cand.size() < nk) cand.resize(nk);
  for (std::size_t c = 0; c < nk; ++c) {
    const std::uint32_t k = kept[c].second;
    cand[c] = Candidate{kept[c].first, wide_.order[k], Eigen::Vector3f(wide_x_[k], wide_y_[k], wide_z_[k])};
  }
  std::size_t nc = nk;
  if (nc > k_max) {
    // std::pair<float, std::uint32_t>'s operator<, as the candidates were compared before (ties broken by index):
    // the same comparisons, so the same selection in the same order.
    std::nth_element(cand.begin(), cand.begin() + std::ptrdiff_t(k_max), cand.begin() + std::ptrdiff_t(nc),
                     [](const Candidate& a, const Candidate& b) {
                       return a.d2 < b.d2 || (!(b.d2 < a.d2) && a.i < b.i);
                     });
    nc = k_max;
  }
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t c = 0; c < nc; ++c) m += cand[c].p.cast<double>();
  m /= double(nc);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (std::size_t c = 0; c < nc; ++c) {
    const Eigen::Vector3d d = cand[c].p.cast<double>() - m;
    C += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d nv = es.eigenvectors().col(0);
  if (!nv.allFinite()) return false;
  normal = nv.cast<float>();
  return true;
}

std::size_t NearestPlaneMap::planes() const {
  std::size_t k = 0;
  Eigen::Vector3f n;
  for (std::uint32_t i = 0; i < down_.size(); ++i) k += normalOf(i, scratch_, n);
  return k;
}

bool NearestPlaneMap::match(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos,
                            Eigen::Vector3d& centre, Eigen::Vector3d& normal) const {
  const Eigen::Vector3f pf = p.cast<float>();
  const auto* r = blocks_.find(blockKey(pf));
  if (!r) return false;
  const Entry* first = entries_.data() + r->first;
  const Entry* last = entries_.data() + r->second;
  // The nearest point that has a normal (a point without one is skipped, as if it were not in the map); its entry
  // (the point's position read there: down_ is not in cache).
  const Entry* be = nullptr;
  Eigen::Vector3f nb;
  // Points found without a normal while the other thread was still at them (their state not final yet).
  std::vector<std::uint32_t>& none = scratch_.none;
  none.clear();
  for (;;) {
    be = nearestCandidate(first, last, pf, none);
    if (!be || normalOf(be->i, scratch_, nb)) break;
    none.push_back(be->i);
  }
  if (!be) return false;
  const Eigen::Vector3d nm = nb.cast<double>();
  if (n.squaredNorm() > 0 && std::abs(nm.dot(n)) < min_cos) return false;
  centre = be->p.cast<double>();
  normal = nm;
  return true;
}

}  // namespace thermomap
