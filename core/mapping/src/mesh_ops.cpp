// Mesh clean-up for the TSDF mesher; meshoptimizer (decimation) stays in this file.
#include <meshoptimizer.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include <numeric>
#include <unordered_map>

#include "tsdf_internal.h"

namespace thermomap::detail {

std::size_t faceComponents(const std::vector<Eigen::Vector3i>& faces, std::size_t vertex_count,
                           std::vector<int>& label) {
  std::vector<int> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  };
  for (const auto& f : faces)
    for (int k = 1; k < 3; ++k) {
      const int a = find(f[0]), b = find(f[k]);
      if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
    }
  std::vector<int> root_label(vertex_count, -1);
  label.resize(faces.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const int r = find(faces[i][0]);
    if (root_label[std::size_t(r)] < 0) root_label[std::size_t(r)] = int(n++);
    label[i] = root_label[std::size_t(r)];
  }
  return n;
}

namespace {
void compact(Mesh3& m) {
  std::vector<int> remap(m.v.size(), -1);
  std::vector<Eigen::Vector3f> v;
  v.reserve(m.v.size());
  for (auto& f : m.f)
    for (int k = 0; k < 3; ++k) {
      int& r = remap[std::size_t(f[k])];
      if (r < 0) {
        r = int(v.size());
        v.push_back(m.v[std::size_t(f[k])]);
      }
      f[k] = r;
    }
  m.v = std::move(v);
}
}  // namespace

void dropSmallPieces(Mesh3& m, std::size_t min_triangles) {
  if (min_triangles <= 1 || m.f.empty()) return;
  std::vector<int> label;
  const std::size_t n = faceComponents(m.f, m.v.size(), label);
  std::vector<std::size_t> size(n, 0);
  for (int l : label) ++size[std::size_t(l)];
  std::size_t j = 0;
  for (std::size_t i = 0; i < m.f.size(); ++i)
    if (size[std::size_t(label[i])] >= min_triangles) m.f[j++] = m.f[i];
  m.f.resize(j);
  compact(m);
}

void decimate(Mesh3& m, double max_error_m, int threads, double tile_m) {
  if (m.f.size() < 4) return;
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed vertices");
  // Connected pieces are simplified independently, in parallel, largest first; nothing is locked, so a border
  // collapses only along itself. A piece larger than kTileFaces is cut into tiles of tile_m (by face centroid),
  // each simplified with its borders locked, so the tiles still meet vertex for vertex.
  constexpr std::size_t kTileFaces = 150000;
  std::vector<int> label;
  const std::size_t pieces = faceComponents(m.f, m.v.size(), label);
  std::vector<std::vector<std::uint32_t>> by_piece(pieces);
  for (std::size_t i = 0; i < m.f.size(); ++i) by_piece[std::size_t(label[i])].push_back(std::uint32_t(i));
  std::vector<std::vector<std::uint32_t>> tiles;
  std::vector<char> locked;
  const float inv = float(1.0 / tile_m);
  for (auto& piece : by_piece) {
    if (piece.size() <= kTileFaces) {
      tiles.push_back(std::move(piece));
      locked.push_back(0);
      continue;
    }
    std::unordered_map<std::uint64_t, std::size_t> tile_of;
    for (std::uint32_t f : piece) {
      const Eigen::Vector3f c = (m.v[std::size_t(m.f[f][0])] + m.v[std::size_t(m.f[f][1])] + m.v[std::size_t(m.f[f][2])]) / 3.f;
      const auto q = [&](float x) { return std::uint64_t(std::int64_t(std::floor(x * inv)) + (1 << 20)) & 0x1fffff; };
      auto [it, fresh] = tile_of.emplace(q(c.x()) << 42 | q(c.y()) << 21 | q(c.z()), tiles.size());
      if (fresh) tiles.emplace_back(), locked.push_back(1);
      tiles[it->second].push_back(f);
    }
  }
  std::vector<std::size_t> order(tiles.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return tiles[x].size() > tiles[y].size(); });
  std::vector<std::vector<Eigen::Vector3i>> result(tiles.size());
  // Quadric error, target count 0: collapses edges until the next one would move the surface by more than
  // max_error_m. Flat areas go, edges and corners (large quadric error) stay.
  auto work = [&](std::size_t t) {
    std::unordered_map<int, unsigned> local;
    std::vector<unsigned> idx, out;
    std::vector<int> global;
    std::vector<float> lpos;
    idx.reserve(3 * tiles[t].size());
    for (std::uint32_t f : tiles[t])
      for (int k = 0; k < 3; ++k) {
        auto [it, fresh] = local.emplace(m.f[f][k], unsigned(global.size()));
        if (fresh) {
          global.push_back(m.f[f][k]);
          const Eigen::Vector3f& p = m.v[std::size_t(m.f[f][k])];
          lpos.insert(lpos.end(), {p.x(), p.y(), p.z()});
        }
        idx.push_back(it->second);
      }
    out.resize(idx.size());
    // meshoptimizer's error is relative to the extent of the vertices it is given.
    const float extent = meshopt_simplifyScale(lpos.data(), global.size(), 3 * sizeof(float));
    const float target = extent > 0 ? float(max_error_m / double(extent)) : 0.f;
    const std::size_t n = meshopt_simplify(out.data(), idx.data(), idx.size(), lpos.data(), global.size(),
                                           3 * sizeof(float), 0, target,
                                           locked[t] ? unsigned(meshopt_SimplifyLockBorder) : 0u, nullptr);
    result[t].reserve(n / 3);
    for (std::size_t i = 0; i + 2 < n; i += 3)
      result[t].emplace_back(global[out[i]], global[out[i + 1]], global[out[i + 2]]);
  };
  int workers = threads > 0 ? threads : int(std::thread::hardware_concurrency());
  workers = std::clamp(workers, 1, 16);
  std::atomic<std::size_t> next{0};
  auto run = [&] {
    for (std::size_t t; (t = next.fetch_add(1)) < tiles.size();) work(order[t]);
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(run);
  run();
  for (auto& th : pool) th.join();
  m.f.clear();
  for (const auto& r : result) m.f.insert(m.f.end(), r.begin(), r.end());
  compact(m);
}

void splitLongEdges(Mesh3& m, double max_edge_m) {
  const float max2 = float(max_edge_m * max_edge_m);
  for (int pass = 0; pass < 12; ++pass) {
    std::unordered_map<std::uint64_t, int> mid;  // edge (lo, hi) -> midpoint vertex
    auto key = [](int a, int b) { return std::uint64_t(std::min(a, b)) << 32 | std::uint32_t(std::max(a, b)); };
    for (const auto& f : m.f)
      for (int k = 0; k < 3; ++k) {
        const int a = f[k], b = f[(k + 1) % 3];
        if ((m.v[std::size_t(a)] - m.v[std::size_t(b)]).squaredNorm() > max2 && !mid.count(key(a, b))) {
          mid.emplace(key(a, b), int(m.v.size()));
          m.v.push_back(0.5f * (m.v[std::size_t(a)] + m.v[std::size_t(b)]));
        }
      }
    if (mid.empty()) return;
    std::vector<Eigen::Vector3i> out;
    out.reserve(m.f.size() * 2);
    for (const auto& f : m.f) {
      int e[3];
      int n = 0;
      for (int k = 0; k < 3; ++k) {
        auto it = mid.find(key(f[k], f[(k + 1) % 3]));
        e[k] = it == mid.end() ? -1 : it->second;
        n += e[k] >= 0;
      }
      if (n == 0) {
        out.push_back(f);
      } else if (n == 3) {
        out.emplace_back(f[0], e[0], e[2]);
        out.emplace_back(e[0], f[1], e[1]);
        out.emplace_back(e[2], e[1], f[2]);
        out.emplace_back(e[0], e[1], e[2]);
      } else if (n == 1) {
        const int k = e[0] >= 0 ? 0 : e[1] >= 0 ? 1 : 2;  // split edge k: f[k] - f[k+1]
        out.emplace_back(f[k], e[k], f[(k + 2) % 3]);
        out.emplace_back(e[k], f[(k + 1) % 3], f[(k + 2) % 3]);
      } else {
        const int k = e[0] < 0 ? 0 : e[1] < 0 ? 1 : 2;  // the edge not split: f[k] - f[k+1]
        const int a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
        const int mbc = e[(k + 1) % 3], mca = e[(k + 2) % 3];
        out.emplace_back(mca, mbc, c);
        out.emplace_back(a, b, mbc);
        out.emplace_back(a, mbc, mca);
      }
    }
    m.f = std::move(out);
  }
}

void vertexNormals(ThermoMesh& mesh) {
  mesh.normals.assign(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[std::size_t(f[1])] - mesh.vertices[std::size_t(f[0])])
                                  .cross(mesh.vertices[std::size_t(f[2])] - mesh.vertices[std::size_t(f[0])]);
    for (int k = 0; k < 3; ++k) mesh.normals[std::size_t(f[k])] += n;
  }
  for (auto& n : mesh.normals) {
    const float l = n.norm();
    if (l > 0) n /= l;
  }
}

}  // namespace thermomap::detail
