#pragma once
// Thermal texture atlas of a mesh, at the camera's resolution rather than the LiDAR's:
//  - each face takes its texture from its best keyframe view: in front of the camera, inside the image, within
//    max_range and max_incidence, not occluded by the mesh itself (an Embree ray from the camera to the face),
//    scored by frontality, nearness and image sharpness (motion blur); one smoothing pass moves a face to its
//    neighbours' view when that view sees it nearly as well (fewer seams);
//  - faces with the same view that touch make a chart; a chart is laid out as its projection into its view's
//    image, scaled so a texel is texel_m up to texel_range_m and follows the camera's footprint beyond;
//    charts are shelf-packed into one atlas;
//  - every texel inside a face is sampled at its own 3D point, projected into the view (bilinear raw counts ->
//    apparent kelvin -> object parameters in radiance space, MapBuilder's params().object): exact wherever a
//    viewer interpolates the texture coordinates;
//  - seam levelling (after mvs-texturing, Waechter et al. 2014, simplified): one temperature offset per chart,
//    least squares over the vertices charts share, pulled towards 0;
//  - faces no view sees map to one "no temperature" texel (NaN).
// The atlas: row 0 is the top (v = 1); texel (x, y) has uv ((x + 0.5) / width, 1 - (y + 0.5) / height).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/map_types.h"

namespace thermomap {

struct AtlasParams {
  double texel_m = 0.01;            // texel edge up to texel_range_m (registry: mesh.texel_m)
  double texel_range_m = 5.0;       // beyond, the texel grows like the camera's pixel footprint
  double max_range_m = 25.0;        // farthest view a face takes its texture from
  double max_incidence_deg = 75.0;  // more grazing views are not used
  double distance_scale_m = 8.0;    // score: cos(incidence) / (1 + (d / scale)^2) * sharpness
  double image_border_px = 2.0;     // a face must project this far inside the image
  bool level_seams = true;
  int max_atlas_px = 16384;         // atlas side bound; texels grow when the charts do not fit
  int threads = 0;                  // 0 = one per hardware thread
};

struct TexturedMesh {
  // Vertices are split where charts meet (one copy per chart); source_vertex maps back to the input mesh.
  std::vector<Eigen::Vector3f> vertices, normals;
  std::vector<Eigen::Vector2f> uv;
  std::vector<std::uint32_t> source_vertex;
  std::vector<Eigen::Vector3i> triangles;  // same order as the input mesh's
  std::vector<std::int32_t> face_view;     // keyframe id each face is textured from, -1 = none
  int width = 0, height = 0;               // atlas
  std::vector<float> atlas_k;              // width * height kelvin, row 0 at the top; NaN = no temperature
};

struct AtlasReport {
  std::size_t faces = 0, textured_faces = 0, charts = 0, views_used = 0;
  double textured_area_m2 = 0, total_area_m2 = 0;
  double texel_m = 0;                 // texel edge at texel_range_m actually used (grows if the atlas is full)
  double fill = 0;                    // fraction of the atlas holding texels
  double seam_rms_before_k = 0, seam_rms_after_k = 0;  // temperature jumps across chart borders
  double visibility_s = 0, layout_s = 0, sample_s = 0;
};

// Throws InputError when no keyframe has a thermal image, or a parameter is out of range (naming it).
TexturedMesh buildTextureAtlas(const ThermoMesh& mesh, const MapBuilder& builder, const AtlasParams& params = {},
                               const ProgressFn& progress = {}, AtlasReport* report = nullptr);

// Per input vertex: the mean of the atlas temperatures at its copies (NaN where none), for vertex-coloured
// formats.
std::vector<float> vertexTemperatures(const TexturedMesh& tm, std::size_t vertex_count);

}  // namespace thermomap
