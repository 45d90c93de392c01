#pragma once
// Surface reconstruction of the thermographic map, three methods, picked by measured quality
// (docs/mapping.md, "Mesh"):
//  - TSDF (default): volumetric fusion of the keyframe sweeps, marching cubes, decimated where flat (tsdf.h);
//    vertex temperatures by the occlusion-aware projection of map points (the texture atlas, texture_atlas.h,
//    carries the camera's resolution).
//  - greedy projection triangulation: over the voxel-filtered points after projecting each onto its
//    local PCA plane (removes LiDAR range noise without moving edges across: the plane fit uses a small
//    neighbourhood). It only connects points that exist, so low-support regions stay open instead of being
//    invented; voxels with too little support and triangles with long edges are trimmed. Vertices are map
//    points, so they take the map's fused, occlusion-aware temperatures (computed once with the cloud).
//  - Poisson: a watertight implicit surface over the same points, then vertices farther than max_edge from
//    every input point (surface no sensor saw) are trimmed; vertex temperatures by the same occlusion-aware
//    projection as map points.
// PCL's console is silenced while it runs; counts come back in MeshReport.
#include <optional>
#include <string>

#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/tsdf.h"

namespace thermomap {

enum class MeshMethod { GreedyProjection, Poisson, Tsdf };
const char* meshMethodName(MeshMethod m);                               // "greedy", "poisson", "tsdf"
std::optional<MeshMethod> meshMethodFromName(const std::string& name);  // also "gp3", "greedy-projection"

struct MeshParams {
  MeshMethod method = MeshMethod::Tsdf;  // measured best on every target (docs/mapping.md); greedy stays selectable
  TsdfParams tsdf;                // the TSDF method's parameters
  int min_support = 2;            // raw depth points a voxel needs to become a vertex
  double min_planarity = 0.0;     // 0..1; drop vertices in scattered neighbourhoods (vegetation, noise)
  double search_radius_m = 0.0;   // 0 = 4 * voxel; neighbourhood of the triangulation
  double max_edge_m = 0.0;        // 0 = 3 * voxel; longer triangle edges are trimmed
  double mu = 2.5;                // greedy projection: max neighbour distance relative to the nearest
  int max_neighbours = 30;        // greedy projection: k nearest neighbours per point (60 meshed building-
                                  // corridor identically, 1.5x slower: bench_mapping_mesh)
  int tile_points = 50000;        // greedy projection: clouds larger than this are triangulated in tiles
                                  // (see mesher.cpp; 0 = one piece)
  int threads = 0;                // tiles in parallel (0 = one worker per hardware thread)
  int poisson_max_depth = 11;     // Poisson octree depth bound (cells ~ one voxel up to this depth)
  bool smooth = true;             // project vertices onto their local plane first
};

// What the reconstruction did, for the caller's log (PCL's own warnings are silenced).
struct MeshReport {
  MeshMethod method = MeshMethod::GreedyProjection;
  std::size_t map_points = 0;             // voxel points of the map
  std::size_t input_points = 0;           // of those, with enough support to be meshed
  std::size_t vertices = 0, triangles = 0;
  std::size_t unconnected_points = 0;     // greedy projection: input points in no triangle
  std::size_t trimmed_triangles = 0;      // edges longer than max_edge
  std::size_t unsupported_triangles = 0;  // Poisson: triangles over surface no input point supports
  double reconstruction_s = 0, total_s = 0;
  TsdfReport tsdf;                        // TSDF: what the volume did
};

// Reconstructs a mesh from the builder's keyframes and colours its vertices.
ThermoMesh buildMesh(const MapBuilder& builder, const MeshParams& params = {}, const ProgressFn& progress = {},
                     MeshReport* report = nullptr);

}  // namespace thermomap
