#pragma once
// Surface reconstruction of the thermographic map. Greedy projection triangulation (PCL) over the
// voxel-filtered points after projecting each onto its local PCA plane (removes LiDAR range noise
// without moving edges across: the plane fit uses a small neighbourhood). It only connects points that
// exist, so low-support regions stay open instead of being invented (Poisson closes holes with surface
// no sensor saw); voxels with too little support and triangles with long edges are trimmed.
// Vertex temperatures come from the keyframes by the same occlusion-aware projection as map points.
#include "thermomap/mapping/map_builder.h"

namespace thermomap {

struct MeshParams {
  int min_support = 2;            // raw depth points a voxel needs to become a vertex
  double min_planarity = 0.0;     // 0..1; drop vertices in scattered neighbourhoods (vegetation, noise)
  double search_radius_m = 0.0;   // 0 = 4 * voxel; neighbourhood of the triangulation
  double max_edge_m = 0.0;        // 0 = 3 * voxel; longer triangle edges are trimmed
  double mu = 2.5;                // greedy projection: max neighbour distance relative to the nearest
  bool smooth = true;             // project vertices onto their local plane first
};

// Reconstructs a mesh from the builder's keyframes and colours its vertices.
ThermoMesh buildMesh(const MapBuilder& builder, const MeshParams& params = {}, const ProgressFn& progress = {});

}  // namespace thermomap
