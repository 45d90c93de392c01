// Every mesh / texture parameter is declared here once: name, range, description and the struct field it
// feeds (whose member initialiser is the default).
#include "thermomap/engine/mesh_params.h"

namespace thermomap {

void declareMeshParameters(ParameterRegistry& r) {
  const MeshParams m;
  const AtlasParams a;
  r.declareString("mesh.method", meshMethodName(m.method),
                  "surface reconstruction: tsdf (volumetric), greedy (greedy projection) or poisson",
                  {"tsdf", "greedy", "poisson"});
  r.declareDouble("mesh.tsdf_voxel_m", m.tsdf.voxel_m, 0.005, 2.0, "TSDF voxel edge (m)");
  r.declareDouble("mesh.tsdf_truncation_voxels", m.tsdf.truncation_voxels, 1, 20,
                  "TSDF band half-width at close range, in voxels (grows with range)");
  r.declareDouble("mesh.tsdf_splat_angle_deg", m.tsdf.splat_angle_deg, 0, 10,
                  "TSDF: each LiDAR point updates a disk of radius range * tan(this) (fills ring gaps)");
  r.declareDouble("mesh.tsdf_min_weight", m.tsdf.min_weight, 0.01, 1000,
                  "TSDF: accumulated weight a voxel needs to count as observed");
  r.declareInt("mesh.tsdf_carve_stride", m.tsdf.carve_stride, 0, 1000,
               "TSDF space carving: every n-th LiDAR ray clears the voxels it crosses (0 = off)");
  r.declareDouble("mesh.tsdf_fill_gap_m", m.tsdf.fill_gap_m, 0, 10,
                  "TSDF: unobserved gaps up to this long between two observed parts of one plane are closed, "
                  "unless a LiDAR ray crosses them (0 = off)");
  r.declareInt("mesh.tsdf_min_piece_triangles", (long long)m.tsdf.min_component_triangles, 0, 1000000,
               "TSDF: connected pieces with fewer triangles are dropped");
  r.declareDouble("mesh.tsdf_decimate_error_m", m.tsdf.decimate_max_error_m, 0, 0.5,
                  "TSDF: decimation where flat stops at this error (0 = no decimation)");
  r.declareInt("mesh.tsdf_decimate_max_triangles", (long long)m.tsdf.decimate_max_triangles, 0, 1000000000,
               "TSDF: meshes with more triangles are not decimated (a bound on the decimation's time)");
  r.declareDouble("mesh.tsdf_max_range_m", m.tsdf.max_range_m, 1, 200,
                  "TSDF: LiDAR points farther than this from the sensor are not integrated");
  r.declareDouble("mesh.texel_m", a.texel_m, 0.001, 1.0, "texture atlas: texel edge up to texel_range_m (m); beyond, it follows the camera's pixel footprint");
  r.declareDouble("mesh.texel_range_m", a.texel_range_m, 0.5, 100,
                  "texture atlas: range up to which a texel is texel_m");
  r.declareDouble("mesh.texture_max_range_m", a.max_range_m, 0.5, 200, "texture atlas: farthest view used for a face");
  r.declareDouble("mesh.texture_max_incidence_deg", a.max_incidence_deg, 1, 89,
                  "texture atlas: more grazing views are not used for a face");
  r.declareBool("mesh.texture_level_seams", a.level_seams, "texture atlas: level temperature offsets between views");
}

MeshParams meshParamsFrom(const ParameterRegistry& r) {
  MeshParams m;
  if (const auto method = meshMethodFromName(r.getString("mesh.method"))) m.method = *method;
  m.tsdf.voxel_m = r.getDouble("mesh.tsdf_voxel_m");
  m.tsdf.truncation_voxels = r.getDouble("mesh.tsdf_truncation_voxels");
  m.tsdf.splat_angle_deg = r.getDouble("mesh.tsdf_splat_angle_deg");
  m.tsdf.min_weight = r.getDouble("mesh.tsdf_min_weight");
  m.tsdf.carve_stride = int(r.getInt("mesh.tsdf_carve_stride"));
  m.tsdf.fill_gap_m = r.getDouble("mesh.tsdf_fill_gap_m");
  m.tsdf.min_component_triangles = std::size_t(r.getInt("mesh.tsdf_min_piece_triangles"));
  m.tsdf.decimate_max_error_m = r.getDouble("mesh.tsdf_decimate_error_m");
  m.tsdf.max_range_m = r.getDouble("mesh.tsdf_max_range_m");
  m.tsdf.decimate_max_triangles = std::size_t(r.getInt("mesh.tsdf_decimate_max_triangles"));
  return m;
}

AtlasParams atlasParamsFrom(const ParameterRegistry& r) {
  AtlasParams a;
  a.texel_m = r.getDouble("mesh.texel_m");
  a.texel_range_m = r.getDouble("mesh.texel_range_m");
  a.max_range_m = r.getDouble("mesh.texture_max_range_m");
  a.max_incidence_deg = r.getDouble("mesh.texture_max_incidence_deg");
  a.level_seams = r.getBool("mesh.texture_level_seams");
  return a;
}

}  // namespace thermomap
