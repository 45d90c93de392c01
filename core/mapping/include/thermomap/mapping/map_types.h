#pragma once
// Plain data of a thermographic map: the point cloud, the mesh and the trajectory, in world
// coordinates, with temperatures in kelvin (NaN = no temperature). No PCL/Embree types here.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "thermomap/geometry/se3.h"

namespace thermomap {

struct ThermoCloud {
  std::vector<Eigen::Vector3f> xyz;   // world frame, metres
  std::vector<float> temp_k;          // per point; NaN when no view saw it
  std::vector<std::uint16_t> views;   // number of thermal views fused into temp_k

  std::size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  void reserve(std::size_t n) {
    xyz.reserve(n);
    temp_k.reserve(n);
    views.reserve(n);
  }
  void push_back(const Eigen::Vector3f& p, float t, std::uint16_t v) {
    xyz.push_back(p);
    temp_k.push_back(t);
    views.push_back(v);
  }
};

struct ThermoMesh {
  std::vector<Eigen::Vector3f> vertices;  // world frame, metres
  std::vector<Eigen::Vector3f> normals;   // per vertex (may be empty)
  std::vector<float> temp_k;              // per vertex; NaN = no temperature
  std::vector<std::uint16_t> views;       // per vertex (may be empty)
  std::vector<Eigen::Vector3i> triangles; // counter-clockwise seen from outside

  std::size_t vertexCount() const { return vertices.size(); }
  std::size_t triangleCount() const { return triangles.size(); }
};

struct TimedPose {
  std::int64_t stamp_ns = 0;
  SE3 T_world_cam;
};

}  // namespace thermomap
