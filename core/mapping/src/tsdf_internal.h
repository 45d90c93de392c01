#pragma once
// Mesh helpers shared by the TSDF mesher and the texture atlas (private to tm_mapping).
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "thermomap/mapping/map_types.h"

namespace thermomap::detail {

struct Mesh3 {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> f;
};

// Connected pieces (sharing vertices) of the faces, as a label per face; returns the number of pieces.
std::size_t faceComponents(const std::vector<Eigen::Vector3i>& faces, std::size_t vertex_count,
                           std::vector<int>& label);
// Drops pieces with fewer than min_triangles faces and the vertices no face uses.
void dropSmallPieces(Mesh3& m, std::size_t min_triangles);
// Decimates where flat (meshoptimizer's quadric edge collapse, stops at max_error_m: edges and corners stay),
// each connected piece on its own (large ones in tiles of tile_m, their seams kept), on `threads` workers.
void decimate(Mesh3& m, double max_error_m, int threads, double tile_m = 8.0);
// Splits every edge longer than max_edge_m at its midpoint, in both faces sharing it (no T-junctions), until
// none is longer.
void splitLongEdges(Mesh3& m, double max_edge_m);
// Area-weighted vertex normals from the faces.
void vertexNormals(ThermoMesh& mesh);

}  // namespace thermomap::detail
