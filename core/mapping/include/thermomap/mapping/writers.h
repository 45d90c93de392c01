#pragma once
// Exporters for the formats surveyors use. Colours come from a ColorScale; temperatures are written
// in kelvin as they are (NaN where a point has none). Every writer throws InputError naming the file
// when it cannot be written; a failed write leaves no partial file under the target name (written to
// FILE.partial, renamed at the end).
#include <functional>
#include <string>
#include <vector>

#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/map_types.h"

namespace thermomap {

// Optional progress callback: fraction done in [0, 1].
using ProgressFn = std::function<void(double)>;

// Clouds.
// Binary little-endian PLY: x y z float, temperature float (K), red green blue uchar, view_count ushort.
void writeCloudPly(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress = {});
// Binary PCD v0.7: x y z temperature (F4), rgb (packed, F4 as PCL writes it), view_count (U2).
void writeCloudPcd(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress = {});
// LAS 1.4, point data record format 7 (RGB, 16-bit channels), 1 mm scale, with an extra-bytes VLR
// declaring "temperature" (float, K) and "view_count" (ushort) after each record.
void writeCloudLas(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress = {});
// CSV with a header row: x,y,z,temperature_k,temperature_c,red,green,blue,view_count.
void writeCloudCsv(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress = {});
// By extension: .ply .pcd .las .csv (case-insensitive). Throws InputError for another extension.
void writeCloud(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                const ProgressFn& progress = {});

// Meshes.
// Binary PLY: vertex x y z float, nx ny nz float (when present), red green blue uchar, temperature float;
// face list uchar int vertex_indices.
void writeMeshPly(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale);
// OBJ with vertex colours ("v x y z r g b") and texture coordinates into a colormap strip
// (u = normalised temperature), plus FILE.mtl and FILE_colormap.png so viewers without vertex-colour
// support show the same colours.
void writeMeshObj(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale);
// glTF 2.0 binary: POSITION, NORMAL (when present), COLOR_0 (normalised ubyte RGBA), _TEMPERATURE (float,
// K, application-specific attribute), uint32 indices, an unlit-looking material.
void writeMeshGlb(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale);
// By extension: .ply .obj .glb.
void writeMesh(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale);

// Trajectories.
// TUM: "stamp_s tx ty tz qx qy qz qw" per line.
void exportTrajectoryTum(const std::string& path, const std::vector<TimedPose>& poses);
// KITTI: 12 numbers per line, the 3x4 row-major T_world_cam.
void exportTrajectoryKitti(const std::string& path, const std::vector<TimedPose>& poses);
// By extension: .tum or .txt -> TUM, .kitti -> KITTI.
void exportTrajectory(const std::string& path, const std::vector<TimedPose>& poses);

// Lower-case extension without the dot ("" when none).
std::string fileExtension(const std::string& path);

}  // namespace thermomap
