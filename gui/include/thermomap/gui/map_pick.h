#pragma once
// Inspection geometry of the map view, without VTK (any thread): the camera as a pinhole (rays through widget
// pixels, projection of world points), picking on the cloud (the nearest point to the ray within a pixel
// tolerance, front-most) or on the textured mesh (ray / triangle, the atlas texel under the hit), the distance to
// the rig path, and section boxes (an oriented box; a slab across the path). Brute force over the points and
// triangles: a pass over 1 M points or 700 k triangles costs a few ms (bench_gui_map3d), less than a BVH build.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "thermomap/mapping/map_types.h"

namespace thermomap {
struct TexturedMesh;
}

namespace thermomap::gui {

// The view's camera (VTK's perspective camera: vertical view angle, the whole widget as viewport).
struct CameraSnapshot {
  Eigen::Vector3d eye = Eigen::Vector3d(0, 0, 1), focal = Eigen::Vector3d::Zero(), up = Eigen::Vector3d::UnitY();
  double view_angle_deg = 30.0;
  int width = 0, height = 0;  // widget pixels
  bool valid() const { return width > 0 && height > 0; }
  Eigen::Vector3d direction() const { return (focal - eye).normalized(); }
  // The ray (origin at the eye, unit direction) through the centre of widget pixel (x, y), y down.
  void rayThrough(double x, double y, Eigen::Vector3d& origin, Eigen::Vector3d& dir) const;
  // Widget position (x right, y down) of a world point; nullopt when behind the eye.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p) const;
  // The ray's angular size of one pixel (radians): the pick tolerance per pixel.
  double radiansPerPixel() const;
};

// An oriented box: centre, axes (unit columns), half sizes along them.
struct SectionBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(1.0);
  bool contains(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d l = axes.transpose() * (p - centre);
    return std::abs(l.x()) <= half.x() && std::abs(l.y()) <= half.y() && std::abs(l.z()) <= half.z();
  }
  static SectionBox aligned(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
  // A slab across the rig path at arc length s_m (clamped): thickness_m along the path's tangent there, the
  // other two sizes unbounded (1 km), so it shows the cross-section of a corridor or a tunnel.
  static std::optional<SectionBox> acrossPath(const std::vector<Eigen::Vector3d>& path, double s_m, double thickness_m);
};

struct PickResult {
  bool hit = false;
  bool on_mesh = false;                 // else a cloud point
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // map frame, metres
  double temp_k = std::numeric_limits<double>::quiet_NaN();
  int views = 0;                        // keyframes that measured the point (nearest map point for the mesh)
  double path_distance_m = std::numeric_limits<double>::quiet_NaN();
  std::int64_t keyframe = -1;           // the keyframe that textured the face (mesh), -1 unknown
  std::size_t index = 0;                // point (cloud) or triangle (mesh) index
};

// Cloud: among points (optionally inside `section`) within tol_rad of the ray, those of the front layer (within
// 10 cm or 2 % of the front-most), and of them the nearest to the ray. xyz: 3
// floats per point; temp_k/views per point (views may be null).
PickResult pickPoints(const float* xyz, const float* temp_k, const std::uint16_t* views, std::size_t n,
                      const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tol_rad,
                      const SectionBox* section = nullptr);
inline PickResult pickCloud(const ThermoCloud& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                            double tol_rad, const SectionBox* section = nullptr) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed points");
  return pickPoints(c.xyz.empty() ? nullptr : c.xyz[0].data(), c.temp_k.data(), c.views.empty() ? nullptr : c.views.data(),
                    c.size(), origin, dir, tol_rad, section);
}
// Mesh: the nearest face hit (inside `section`), the temperature of its atlas texel at the hit.
PickResult pickMesh(const TexturedMesh& m, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                    const SectionBox* section = nullptr);
// The atlas temperature (kelvin, NaN where none) of a mesh face at barycentric (b1, b2).
double atlasTemperatureK(const TexturedMesh& m, std::size_t face, double b1, double b2);
// Shortest distance from p to the polyline (NaN when it is empty).
double distanceToPath(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p);

// Per-axis [q, 1-q] quantile bounds of a set of points (3 floats each; strided to ~200 k): what a fit frames,
// so a few far outliers do not shrink the map to a patch.
Eigen::AlignedBox3d robustBounds(const float* xyz, std::size_t n, double q = 0.01);

}  // namespace thermomap::gui
