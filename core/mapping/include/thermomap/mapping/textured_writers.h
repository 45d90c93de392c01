#pragma once
// Writers of a textured mesh (texture_atlas.h). Each writes the mesh file, its colour-mapped atlas and, beside
// it, the quantitative atlas FILE_temperature.tif: a 32-bit float single-channel TIFF in kelvin, the same size
// as the colour atlas, NaN where no view saw the surface; texel (x, y), row 0 at the top, is the temperature at
// texture coordinate (u, v) = ((x + 0.5) / width, 1 - (y + 0.5) / height) in the OBJ convention (v up).
// Like the other writers, files appear under their names only when complete (InputError naming the file).
#include <string>

#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/texture_atlas.h"

namespace thermomap {

// FILE.obj/.glb -> FILE_temperature.tif
std::string temperatureAtlasPath(const std::string& mesh_path);
// Deflate-compressed float TIFF (kelvin; ImageDescription states the mapping).
void writeTemperatureAtlasTiff(const std::string& path, const TexturedMesh& tm);
// OBJ (v, vt, vn; faces v/vt/vn) + FILE.mtl (map_Kd) + FILE_atlas.png (colour-mapped) + the float TIFF.
void writeTexturedObj(const std::string& path, const TexturedMesh& tm, const ColorScale& scale);
// glTF 2.0 binary: POSITION, NORMAL, TEXCOORD_0, uint32 indices, the colour atlas as an embedded PNG
// (baseColorTexture, KHR_materials_unlit) + the float TIFF beside it.
void writeTexturedGlb(const std::string& path, const TexturedMesh& tm, const ColorScale& scale);
// By extension: .obj or .glb (InputError for another).
void writeTexturedMesh(const std::string& path, const TexturedMesh& tm, const ColorScale& scale);

}  // namespace thermomap
