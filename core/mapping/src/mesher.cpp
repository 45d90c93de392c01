#include "thermomap/mapping/mesher.h"

#include <fcntl.h>
#include <unistd.h>

#include <pcl/console/print.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>
#include <pcl/surface/poisson.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <unordered_set>

namespace thermomap {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

// PCL's console stays quiet while a reconstruction runs (greedy projection warns "Not enough neighbors" for
// every point whose fringe falls outside its k nearest neighbours); what matters is counted in MeshReport.
// The level is process-wide, so concurrent meshers share one guard.
class QuietPcl {
 public:
  QuietPcl() {
    std::lock_guard<std::mutex> lock(mutex());
    if (depth()++ == 0) {
      saved() = pcl::console::getVerbosityLevel();
      pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    }
  }
  ~QuietPcl() {
    std::lock_guard<std::mutex> lock(mutex());
    if (--depth() == 0) pcl::console::setVerbosityLevel(saved());
  }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& depth() {
    static int d = 0;
    return d;
  }
  static pcl::console::VERBOSITY_LEVEL& saved() {
    static pcl::console::VERBOSITY_LEVEL l = pcl::console::L_INFO;
    return l;
  }
};

// Greedy projection over one cloud. PCL 1.13 looks for the seed of every new connected part by scanning the
// point states from the start, which is quadratic in the number of parts (isolated points each make one):
// that scan was 94% of the time on a 0.76 M point campus map. So large clouds are cut into tiles of at most
// mp.tile_points (a k-d split at the median of the longest side), each triangulated with a margin of one
// search radius of its neighbours' points, in parallel; a triangle belongs to the tile holding its centroid.
std::vector<pcl::Vertices> greedyOne(const Cloud::Ptr& cloud, const MeshParams& mp, double radius) {
  pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
  tree->setInputCloud(cloud);
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp;
  gp.setSearchRadius(radius);
  gp.setMu(mp.mu);
  gp.setMaximumNearestNeighbors(mp.max_neighbours);
  gp.setMaximumSurfaceAngle(M_PI / 4);
  gp.setMinimumAngle(M_PI / 18);
  gp.setMaximumAngle(2 * M_PI / 3);
  gp.setNormalConsistency(true);
  gp.setInputCloud(cloud);
  gp.setSearchMethod(tree);
  std::vector<pcl::Vertices> polygons;
  gp.reconstruct(polygons);
  return polygons;
}

struct Tile {
  Eigen::Vector3f lo, hi;  // core box, half-open [lo, hi)
  std::vector<std::uint32_t> points;
};

void splitTiles(const Cloud& cloud, Tile&& t, std::size_t max_points, std::vector<Tile>& out) {
  if (t.points.size() <= max_points) {
    out.push_back(std::move(t));
    return;
  }
  int axis;
  (t.hi - t.lo).maxCoeff(&axis);
  auto mid = t.points.begin() + std::ptrdiff_t(t.points.size() / 2);
  std::nth_element(t.points.begin(), mid, t.points.end(), [&](std::uint32_t a, std::uint32_t b) {
    return cloud[a].getVector3fMap()[axis] < cloud[b].getVector3fMap()[axis];
  });
  const float split = cloud[*mid].getVector3fMap()[axis];
  Tile a{t.lo, t.hi, {}}, b{t.lo, t.hi, {}};
  a.hi[axis] = split;
  b.lo[axis] = split;
  for (std::uint32_t i : t.points) (cloud[i].getVector3fMap()[axis] < split ? a : b).points.push_back(i);
  if (a.points.empty() || b.points.empty()) {  // all on the split plane: stop here
    out.push_back(std::move(t));
    return;
  }
  t.points.clear();
  t.points.shrink_to_fit();
  splitTiles(cloud, std::move(a), max_points, out);
  splitTiles(cloud, std::move(b), max_points, out);
}

std::vector<pcl::Vertices> greedyTiled(const Cloud::Ptr& cloud, const MeshParams& mp, double radius,
                                       const ProgressFn& progress) {
  QuietPcl quiet;
  if (mp.tile_points <= 0 || cloud->size() <= std::size_t(mp.tile_points)) return greedyOne(cloud, mp, radius);
  Tile root;
  root.lo = root.hi = cloud->front().getVector3fMap();
  for (const auto& q : *cloud) {
    root.lo = root.lo.cwiseMin(q.getVector3fMap());
    root.hi = root.hi.cwiseMax(q.getVector3fMap());
  }
  root.hi.array() += 1e-3f;
  root.points.resize(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) root.points[i] = std::uint32_t(i);
  std::vector<Tile> tiles;
  splitTiles(*cloud, std::move(root), std::size_t(mp.tile_points), tiles);

  std::vector<std::vector<pcl::Vertices>> per_tile(tiles.size());
  const float margin = float(radius);
  std::atomic<std::size_t> next{0}, done{0};
  auto work = [&](bool report) {
    for (std::size_t ti; (ti = next.fetch_add(1)) < tiles.size();) {
      const Tile& t = tiles[ti];
      const Eigen::Vector3f lo = t.lo.array() - margin, hi = t.hi.array() + margin;
      Cloud::Ptr sub(new Cloud);
      std::vector<std::uint32_t> global;
      for (std::size_t i = 0; i < cloud->size(); ++i) {
        const Eigen::Vector3f q = (*cloud)[i].getVector3fMap();
        if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) {
          sub->push_back((*cloud)[i]);
          global.push_back(std::uint32_t(i));
        }
      }
      if (sub->size() >= 3) {
        for (auto& poly : greedyOne(sub, mp, radius)) {
          if (poly.vertices.size() != 3) continue;
          Eigen::Vector3f c = Eigen::Vector3f::Zero();
          for (auto& v : poly.vertices) {
            c += (*sub)[v].getVector3fMap();
            v = global[v];
          }
          c /= 3.f;
          if ((c.array() >= t.lo.array()).all() && (c.array() < t.hi.array()).all()) per_tile[ti].push_back(poly);
        }
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (report && progress) progress(double(d) / double(tiles.size()));
    }
  };
  const int workers = int(std::clamp<std::size_t>(mp.threads > 0 ? std::size_t(mp.threads) : std::thread::hardware_concurrency(), 1, 16));
  std::vector<std::thread> pool;
  for (int w = 1; w < std::min<int>(workers, int(tiles.size())); ++w) pool.emplace_back(work, false);
  work(true);
  for (auto& th : pool) th.join();
  std::vector<pcl::Vertices> all;
  for (auto& v : per_tile) all.insert(all.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  return all;
}

// Sends stdout to /dev/null while alive (process-wide; only around third-party code that printf()s).
class QuietStdout {
 public:
  QuietStdout() {
    std::fflush(stdout);
    saved_ = ::dup(1);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 1);
    if (null >= 0) ::close(null);
  }
  ~QuietStdout() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, 1);
      ::close(saved_);
    }
  }
  QuietStdout(const QuietStdout&) = delete;
  QuietStdout& operator=(const QuietStdout&) = delete;

 private:
  int saved_ = -1;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Keeps the triangles whose edges are all at most max_edge, drops unused vertices, winds every triangle
// counter-clockwise seen from the side its vertex normals face (towards the cameras).
void collectTriangles(const Cloud& cloud, const std::vector<pcl::Vertices>& polygons, float max_edge, ThermoMesh& mesh,
                      std::vector<std::uint32_t>& source, MeshReport& rep) {
  std::vector<int> remap(cloud.size(), -1);
  mesh.triangles.reserve(polygons.size());
  // Greedy projection occasionally emits the same triangle twice; keep one.
  struct TriHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& t) const {
      return std::size_t(t[0]) * 0x9E3779B97F4A7C15ull ^ std::size_t(t[1]) * 0xC2B2AE3D27D4EB4Full ^
             std::size_t(t[2]) * 0x165667B19E3779F9ull;
    }
  };
  std::unordered_set<std::array<std::uint32_t, 3>, TriHash> seen;
  seen.reserve(polygons.size());
  for (const auto& poly : polygons) {
    if (poly.vertices.size() != 3) continue;
    std::array<std::uint32_t, 3> key{std::uint32_t(poly.vertices[0]), std::uint32_t(poly.vertices[1]),
                                     std::uint32_t(poly.vertices[2])};
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) continue;
    const auto pa = cloud[poly.vertices[0]].getVector3fMap(), pb = cloud[poly.vertices[1]].getVector3fMap(),
               pc = cloud[poly.vertices[2]].getVector3fMap();
    if ((pa - pb).norm() > max_edge || (pb - pc).norm() > max_edge || (pc - pa).norm() > max_edge) {
      ++rep.trimmed_triangles;
      continue;
    }
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = poly.vertices[k];
      if (remap[v] < 0) {
        remap[v] = int(mesh.vertices.size());
        mesh.vertices.push_back(cloud[v].getVector3fMap());
        mesh.normals.push_back(cloud[v].getNormalVector3fMap());
        source.push_back(v);
      }
      tri[k] = remap[v];
    }
    const Eigen::Vector3f n =
        (mesh.vertices[tri[1]] - mesh.vertices[tri[0]]).cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    if (n.dot(mesh.normals[tri[0]] + mesh.normals[tri[1]] + mesh.normals[tri[2]]) < 0) std::swap(tri[1], tri[2]);
    mesh.triangles.push_back(tri);
  }
}

}  // namespace

const char* meshMethodName(MeshMethod m) {
  return m == MeshMethod::Poisson ? "poisson" : m == MeshMethod::Tsdf ? "tsdf" : "greedy";
}
std::optional<MeshMethod> meshMethodFromName(const std::string& name) {
  if (name == "greedy" || name == "greedy-projection" || name == "gp3") return MeshMethod::GreedyProjection;
  if (name == "poisson") return MeshMethod::Poisson;
  if (name == "tsdf") return MeshMethod::Tsdf;
  return std::nullopt;
}

ThermoMesh buildMesh(const MapBuilder& builder, const MeshParams& mp, const ProgressFn& progress, MeshReport* report) {
  auto tick = [&](double f) {
    if (progress) progress(f);
  };
  MeshReport rep;
  rep.method = mp.method;
  const auto t_start = std::chrono::steady_clock::now();
  // New vertices (TSDF, Poisson) take the occlusion-aware temperature of their surface point in the keyframes.
  auto colourByProjection = [&](ThermoMesh& m) {
    const PointTemperatures t = builder.temperaturesAt(m.vertices, m.normals, [&](double f) { tick(0.7 + 0.3 * f); });
    m.temp_k = t.temp_k;
    m.views = t.views;
  };
  auto finish = [&](ThermoMesh m) {
    rep.vertices = m.vertexCount();
    rep.triangles = m.triangleCount();
    rep.total_s = secondsSince(t_start);
    if (report) *report = rep;
    tick(1.0);
    return m;
  };
  const double voxel = std::max(builder.params().voxel_m, 0.02);
  const bool greedy = mp.method == MeshMethod::GreedyProjection;
  if (mp.method == MeshMethod::Tsdf) {
    const auto t_rec = std::chrono::steady_clock::now();
    ThermoMesh mesh = buildTsdfMesh(builder, mp.tsdf, [&](double f) { tick(0.7 * f); }, &rep.tsdf);
    rep.reconstruction_s = secondsSince(t_rec);
    rep.map_points = builder.sharedGeometry()->xyz.size();
    colourByProjection(mesh);
    return finish(std::move(mesh));
  }

  // Greedy projection connects map points, so its vertices take the fused temperatures of those points
  // (computed once, shared with the cloud). Poisson makes new vertices: they are coloured by projection below.
  std::shared_ptr<const MapBuilder::Fused> fused;
  std::shared_ptr<const MapBuilder::Geometry> geometry;
  if (greedy) {
    fused = builder.fused([&](double f) { tick(0.5 * f); });
    geometry = fused->geometry;
  } else {
    geometry = builder.sharedGeometry();
  }
  const MapBuilder::Geometry& g = *geometry;
  rep.map_points = g.xyz.size();
  tick(0.5);

  // Input: well-supported voxels, optionally projected onto their local plane (range noise removed).
  Cloud::Ptr cloud(new Cloud);
  std::vector<std::uint32_t> map_index;
  cloud->reserve(g.xyz.size());
  map_index.reserve(g.xyz.size());
  for (std::size_t i = 0; i < g.xyz.size(); ++i) {
    if (g.support[i] < mp.min_support || g.planarity[i] < mp.min_planarity) continue;
    const Eigen::Vector3f& p = mp.smooth ? g.on_plane[i] : g.xyz[i];
    pcl::PointNormal pn;
    pn.x = p.x();
    pn.y = p.y();
    pn.z = p.z();
    pn.normal_x = g.normals[i].x();
    pn.normal_y = g.normals[i].y();
    pn.normal_z = g.normals[i].z();
    pn.curvature = 0;
    cloud->push_back(pn);
    map_index.push_back(std::uint32_t(i));
  }
  rep.input_points = cloud->size();
  ThermoMesh mesh;
  if (cloud->size() < 3) {
    if (report) *report = rep;
    return mesh;
  }

  const float max_edge = float(mp.max_edge_m > 0 ? mp.max_edge_m : 3.0 * voxel);
  std::vector<std::uint32_t> source;  // mesh vertex -> index in the reconstruction's point list
  const auto t_rec = std::chrono::steady_clock::now();
  if (greedy) {
    const double radius = mp.search_radius_m > 0 ? mp.search_radius_m : 4.0 * voxel;
    std::vector<pcl::Vertices> polygons = greedyTiled(cloud, mp, radius, [&](double f) { tick(0.5 + 0.4 * f); });
    rep.reconstruction_s = secondsSince(t_rec);
    tick(0.9);
    collectTriangles(*cloud, polygons, max_edge, mesh, source, rep);
    rep.unconnected_points = cloud->size() - mesh.vertices.size();
    mesh.temp_k.resize(mesh.vertices.size());
    mesh.views.resize(mesh.vertices.size());
    for (std::size_t v = 0; v < source.size(); ++v) {
      const std::uint32_t i = map_index[source[v]];
      mesh.temp_k[v] = fused->temperatures.temp_k[i];
      mesh.views[v] = fused->temperatures.views[i];
    }
  } else {
    // Poisson over the bounding cube; depth from the voxel size so cells are about one voxel.
    Eigen::Vector3f lo = cloud->front().getVector3fMap(), hi = lo;
    for (const auto& q : *cloud) {
      lo = lo.cwiseMin(q.getVector3fMap());
      hi = hi.cwiseMax(q.getVector3fMap());
    }
    const double extent = double((hi - lo).maxCoeff()) * 1.1;
    const int depth = std::clamp(int(std::ceil(std::log2(std::max(1.0, extent / voxel)))), 6, mp.poisson_max_depth);
    pcl::Poisson<pcl::PointNormal> poisson;
    poisson.setDepth(depth);
    poisson.setSamplesPerNode(1.5f);
    poisson.setPointWeight(4.0f);
    poisson.setManifold(true);
    poisson.setThreads(1);
    poisson.setInputCloud(cloud);
    Cloud out;
    std::vector<pcl::Vertices> polygons;
    {
      QuietPcl quiet;
      QuietStdout quiet_stdout;  // PCL's Poisson code prints "Vertex pair not in list" with printf
      poisson.reconstruct(out, polygons);
    }
    rep.reconstruction_s = secondsSince(t_rec);
    tick(0.7);
    // Low support trimmed: a vertex farther than max_edge from every input point is invented surface
    // (Poisson closes every hole); triangles touching one are dropped.
    pcl::search::KdTree<pcl::PointNormal> tree;
    tree.setInputCloud(cloud);
    pcl::Indices nn(1);
    std::vector<float> d2(1);
    Cloud kept;
    std::vector<int> keep(out.size(), -1);
    for (std::size_t v = 0; v < out.size(); ++v) {
      if (tree.nearestKSearch(out[v], 1, nn, d2) < 1 || d2[0] > max_edge * max_edge) continue;
      pcl::PointNormal pn = out[v];
      pn.getNormalVector3fMap() = (*cloud)[std::size_t(nn[0])].getNormalVector3fMap();  // camera-facing
      keep[v] = int(kept.size());
      kept.push_back(pn);
    }
    std::vector<pcl::Vertices> supported;
    for (const auto& poly : polygons) {
      if (poly.vertices.size() != 3) continue;
      pcl::Vertices t;
      for (auto v : poly.vertices)
        if (keep[v] >= 0) t.vertices.push_back(std::uint32_t(keep[v]));
      if (t.vertices.size() == 3) supported.push_back(t);
      else ++rep.unsupported_triangles;
    }
    collectTriangles(kept, supported, max_edge, mesh, source, rep);
    colourByProjection(mesh);
  }
  return finish(std::move(mesh));
}

}  // namespace thermomap
