#pragma once
// Volumetric surface reconstruction of the map: a truncated signed distance field in a sparse volume (8^3
// voxel blocks in a hash), integrated from every keyframe's LiDAR sweep at the keyframe's *current* pose (so
// a loop-corrected builder integrates corrected sweeps: no doubled walls), then marching cubes.
//  - Each sweep point updates the voxels of a small disk around it, on the plane given by the map's PCA normal
//    there (point-to-plane signed distance, positive towards the sensor): a VLP-16 sweep's rings are 2 deg apart
//    (35 cm at 10 m), so a per-ray update alone leaves a facade as ring strips. The disk radius and the band
//    grow with range (far points are sparser and noisier), and far samples weigh less.
//  - Space carving: every carve_stride-th ray walks the volume from the sensor to just before its hit; voxels
//    it crosses that the volume holds as inside (negative) get a free-space sample (removes surfaces a later
//    sweep sees through: moved objects, stray returns).
//  - Gap filling: unobserved runs of voxels (up to fill_gap_m) along the volume's axes between two observed
//    ends of one plane are interpolated - the floor a VLP-16 cannot see around the walker - unless a LiDAR
//    ray crosses them (an opening: then the whole connected hole stays open).
//  - Only cubes whose eight corners are observed (weight >= min_weight) make triangles: nothing is closed over
//    unseen space; connected pieces under min_component_triangles are dropped (stray returns).
//  - Flat areas are decimated (quadric edge collapse up to an error bound: edges and corners kept).
// Integration runs on `threads` workers (one volume each, summed: the result does not depend on the count).
#include <cstddef>

#include "thermomap/mapping/map_builder.h"

namespace thermomap {

struct TsdfParams {
  double voxel_m = 0.05;            // voxel edge (registry: mesh.tsdf_voxel_m)
  double truncation_voxels = 3.0;   // half-width of the signed distance band at close range, in voxels
  double range_noise_m = 0.02;      // LiDAR range noise (1 sigma): the band is at least 3 sigma + truncation_per_m
  double truncation_per_m = 0.005;  // * range (far returns are noisier)
  double splat_angle_deg = 1.4;     // disk radius around each point = range * tan(this) (VLP-16 rings: 2 deg)
  double max_splat_m = 0.15;        // disk radius bounds: [voxel / 2, this]
  double max_stretch = 4.0;         // at grazing incidence the disk stretches along the ray by up to this (1 / cos 75 deg)
  double min_planarity = 0.4;       // sweep points whose map neighbourhood is less planar are left out
  double coarse_normal_m = 0.3;     // ... unless a plane fit over 3x3x3 cells of this edge holds them (0 = off),
  double coarse_normal_range_m = 10.0;  // for points up to this range (farther lone rings cost more than they add)
  double min_range_m = 0.4;         // sweep points outside [min, max] range are not integrated
  double max_range_m = 20.0;          // (the camera textures faces within 25 m)
  double weight_range_m = 10.0;     // sample weight 1 / (1 + (range / this)^2)
  double min_weight = 1.0;          // a voxel with less accumulated weight is unobserved
  int carve_stride = 4;             // every n-th ray carves (0 = no carving)
  double fill_gap_m = 3.0;          // unobserved runs up to this long between two observed ends of one plane
                                    // are filled, unless a ray crosses them (0 = off; tsdf_fill.h)
  std::size_t min_component_triangles = 50;  // smaller connected pieces are dropped
  double decimate_max_error_m = 0.004;       // quadric decimation stops at this error (0 = no decimation)
  std::size_t decimate_max_triangles = 100000000;  // larger meshes are not decimated
  double max_edge_m = 0.5;                   // longer edges are split after decimation (a face must fit into
                                             // one camera view to be textured; 0 = no limit)
  int threads = 0;                  // 0 = one per hardware thread
};

struct TsdfReport {
  std::size_t keyframes = 0, points = 0;     // sweep points integrated (after a voxel filter per sweep)
  std::size_t blocks = 0, observed_voxels = 0;
  std::size_t carved_voxel_updates = 0;
  std::size_t triangles_marching = 0, triangles_small_pieces = 0, triangles = 0, vertices = 0;
  bool decimated = false;
  double integrate_s = 0, extract_s = 0, decimate_s = 0;
  double geometry_s = 0, sweeps_s = 0, carve_s = 0, fill_s = 0;  // parts of integrate_s: map normals, splats,
                                                                  // carving, gap filling
  std::size_t fill_runs = 0, fill_runs_crossed = 0, filled_voxels = 0;  // gap runs found, dropped (a ray
                                                                        // crosses them), voxels written
  std::size_t volume_bytes = 0;
};

// Throws InputError when a parameter is out of range (voxel_m <= 0, ...), naming it.
void validate(const TsdfParams& params);

// The TSDF mesh of the builder's keyframes (world frame, normals from the triangles, no temperatures yet).
ThermoMesh buildTsdfMesh(const MapBuilder& builder, const TsdfParams& params = {}, const ProgressFn& progress = {},
                         TsdfReport* report = nullptr);

}  // namespace thermomap
