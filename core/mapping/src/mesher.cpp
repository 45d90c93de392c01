#include "thermomap/mapping/mesher.h"

#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/gp3.h>

#include <cmath>

namespace thermomap {

ThermoMesh buildMesh(const MapBuilder& builder, const MeshParams& mp, const ProgressFn& progress) {
  auto report = [&](double f) {
    if (progress) progress(f);
  };
  const double voxel = std::max(builder.params().voxel_m, 0.02);
  const MapBuilder::Geometry g = builder.geometry();
  report(0.1);

  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  cloud->reserve(g.xyz.size());
  for (std::size_t i = 0; i < g.xyz.size(); ++i) {
    if (g.support[i] < mp.min_support || g.planarity[i] < mp.min_planarity) continue;
    Eigen::Vector3f p = mp.smooth ? g.on_plane[i] : g.xyz[i];
    pcl::PointNormal pn;
    pn.x = p.x();
    pn.y = p.y();
    pn.z = p.z();
    pn.normal_x = g.normals[i].x();
    pn.normal_y = g.normals[i].y();
    pn.normal_z = g.normals[i].z();
    pn.curvature = 0;
    cloud->push_back(pn);
  }
  ThermoMesh mesh;
  if (cloud->size() < 3) return mesh;

  pcl::search::KdTree<pcl::PointNormal>::Ptr tree(new pcl::search::KdTree<pcl::PointNormal>);
  tree->setInputCloud(cloud);
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp;
  gp.setSearchRadius(mp.search_radius_m > 0 ? mp.search_radius_m : 4.0 * voxel);
  gp.setMu(mp.mu);
  gp.setMaximumNearestNeighbors(60);
  gp.setMaximumSurfaceAngle(M_PI / 4);
  gp.setMinimumAngle(M_PI / 18);
  gp.setMaximumAngle(2 * M_PI / 3);
  gp.setNormalConsistency(true);
  gp.setInputCloud(cloud);
  gp.setSearchMethod(tree);
  std::vector<pcl::Vertices> polygons;
  gp.reconstruct(polygons);
  report(0.5);

  // Trim long edges (bridges across gaps the sensor did not close), then drop unused vertices.
  const float max_edge = float(mp.max_edge_m > 0 ? mp.max_edge_m : 3.0 * voxel);
  std::vector<int> remap(cloud->size(), -1);
  for (const auto& poly : polygons) {
    if (poly.vertices.size() != 3) continue;
    const auto& a = (*cloud)[poly.vertices[0]];
    const auto& b = (*cloud)[poly.vertices[1]];
    const auto& c = (*cloud)[poly.vertices[2]];
    const auto pa = a.getVector3fMap(), pb = b.getVector3fMap(), pc = c.getVector3fMap();
    if ((pa - pb).norm() > max_edge || (pb - pc).norm() > max_edge || (pc - pa).norm() > max_edge) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = poly.vertices[k];
      if (remap[v] < 0) {
        remap[v] = int(mesh.vertices.size());
        mesh.vertices.push_back((*cloud)[v].getVector3fMap());
        mesh.normals.push_back((*cloud)[v].getNormalVector3fMap());
      }
      tri[k] = remap[v];
    }
    // Wind counter-clockwise seen from the side the normals face (towards the cameras).
    const Eigen::Vector3f n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]]).cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    if (n.dot(mesh.normals[tri[0]] + mesh.normals[tri[1]] + mesh.normals[tri[2]]) < 0) std::swap(tri[1], tri[2]);
    mesh.triangles.push_back(tri);
  }
  report(0.6);
  PointTemperatures t = builder.temperaturesAt(mesh.vertices, mesh.normals, [&](double f) { report(0.6 + 0.4 * f); });
  mesh.temp_k = std::move(t.temp_k);
  mesh.views = std::move(t.views);
  report(1.0);
  return mesh;
}

}  // namespace thermomap
