#include "thermomap/mapping/textured_writers.h"

#include <nlohmann/json.hpp>
#include <tiffio.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "atomic_file.h"
#include "glb_buffer.h"
#include "thermomap/io/png.h"
#include "thermomap/mapping/writers.h"

namespace thermomap {
namespace fs = std::filesystem;
namespace {

using detail::AtomicFile;

void checkTextured(const TexturedMesh& tm, const std::string& path) {
  if (tm.uv.size() != tm.vertices.size() || tm.width <= 0 || tm.height <= 0 ||
      tm.atlas_k.size() != std::size_t(tm.width) * std::size_t(tm.height))
    throw std::invalid_argument(path + ": textured mesh arrays are inconsistent");
}

std::vector<std::uint8_t> colourAtlasPng(const TexturedMesh& tm, const ColorScale& scale) {
  std::vector<Rgb8> rgb(tm.atlas_k.size());
  scale.map(tm.atlas_k.data(), tm.atlas_k.size(), rgb.data());
  return encodePngRgb8(reinterpret_cast<const std::uint8_t*>(rgb.data()), tm.width, tm.height, 1);
}

std::string stemOf(const std::string& path) { return (fs::path(path).parent_path() / fs::path(path).stem()).string(); }

Eigen::Vector3f unitNormal(const TexturedMesh& tm, std::size_t i) {
  if (i >= tm.normals.size() || tm.normals[i].norm() == 0) return Eigen::Vector3f(0, 0, 1);
  return tm.normals[i].normalized();
}

}  // namespace

std::string temperatureAtlasPath(const std::string& mesh_path) { return stemOf(mesh_path) + "_temperature.tif"; }

void writeTemperatureAtlasTiff(const std::string& path, const TexturedMesh& tm) {
  checkTextured(tm, path);
  std::error_code ec;
  if (!fs::path(path).parent_path().empty()) fs::create_directories(fs::path(path).parent_path(), ec);
  const std::string tmp = path + ".partial";
  TIFFSetWarningHandler(nullptr);
  TIFF* t = TIFFOpen(tmp.c_str(), "w");
  if (!t) throw InputError(path + ": cannot open for writing");
  bool ok = TIFFSetField(t, TIFFTAG_IMAGEWIDTH, std::uint32_t(tm.width)) &&
            TIFFSetField(t, TIFFTAG_IMAGELENGTH, std::uint32_t(tm.height)) &&
            TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1) && TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 32) &&
            TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_IEEEFP) &&
            TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK) &&
            TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) &&
            TIFFSetField(t, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE) &&
            TIFFSetField(t, TIFFTAG_PREDICTOR, PREDICTOR_FLOATINGPOINT) &&
            TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, 64) &&
            TIFFSetField(t, TIFFTAG_SOFTWARE, "ThermoMap") &&
            TIFFSetField(t, TIFFTAG_IMAGEDESCRIPTION,
                         "ThermoMap temperature atlas: kelvin, NaN = no temperature; texel (x, y), row 0 at the top, "
                         "is texture coordinate u = (x + 0.5) / width, v = 1 - (y + 0.5) / height (OBJ convention)");
  std::vector<float> row(std::size_t(tm.width));
  for (int y = 0; ok && y < tm.height; ++y) {
    std::copy_n(tm.atlas_k.data() + std::size_t(y) * std::size_t(tm.width), std::size_t(tm.width), row.data());
    ok = TIFFWriteScanline(t, row.data(), std::uint32_t(y), 0) == 1;
  }
  TIFFClose(t);
  if (!ok) {
    fs::remove(tmp, ec);
    throw InputError(path + ": TIFF write failed (disk full?)");
  }
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot rename " + tmp + " into place: " + ec.message());
}

void writeTexturedObj(const std::string& path, const TexturedMesh& tm, const ColorScale& scale) {
  checkTextured(tm, path);
  const std::string stem = stemOf(path);
  const std::string png_name = fs::path(stem).filename().string() + "_atlas.png";
  const std::string mtl_name = fs::path(stem).filename().string() + ".mtl";
  writePngFile(stem + "_atlas.png", colourAtlasPng(tm, scale));
  {
    AtomicFile m(stem + ".mtl");
    m.out() << "# ThermoMap thermal texture atlas (" << colormapName(scale.colormap) << ", " << scale.lo_k << " to "
            << scale.hi_k << " K); kelvin per texel in " << fs::path(temperatureAtlasPath(path)).filename().string()
            << "\nnewmtl thermal\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " << png_name << "\n";
    m.commit();
  }
  AtomicFile f(path);
  auto& out = f.out();
  out << "# ThermoMap textured mesh: " << tm.vertices.size() << " vertices, " << tm.triangles.size()
      << " triangles\nmtllib " << mtl_name << "\nusemtl thermal\n";
  // One buffer per block of lines, numbers by std::to_chars (printf's locale and format parsing were most of
  // the writing time of a multi-million-face OBJ).
  std::string buf;
  buf.reserve(1 << 22);
  auto flush = [&](bool force) {
    if (force || buf.size() > (1u << 22) - 256) {
      out.write(buf.data(), std::streamsize(buf.size()));
      buf.clear();
    }
  };
  char num[64];
  auto put = [&](float x, int precision) {
    const auto r = std::to_chars(num, num + sizeof num, x, std::chars_format::fixed, precision);
    buf.append(num, r.ptr);
  };
  auto putInt = [&](int x) {
    const auto r = std::to_chars(num, num + sizeof num, x);
    buf.append(num, r.ptr);
  };
  for (const auto& v : tm.vertices) {
    buf += "v ";
    put(v.x(), 4), buf += ' ', put(v.y(), 4), buf += ' ', put(v.z(), 4), buf += '\n';
    flush(false);
  }
  for (const auto& t : tm.uv) {
    buf += "vt ";
    put(t.x(), 7), buf += ' ', put(t.y(), 7), buf += '\n';
    flush(false);
  }
  for (std::size_t i = 0; i < tm.vertices.size(); ++i) {
    const Eigen::Vector3f u = unitNormal(tm, i);
    buf += "vn ";
    put(u.x(), 4), buf += ' ', put(u.y(), 4), buf += ' ', put(u.z(), 4), buf += '\n';
    flush(false);
  }
  for (const auto& t : tm.triangles) {
    buf += 'f';
    for (int k = 0; k < 3; ++k) {
      buf += ' ';
      putInt(t[k] + 1), buf += '/', putInt(t[k] + 1), buf += '/', putInt(t[k] + 1);
    }
    buf += '\n';
    flush(false);
  }
  flush(true);
  f.commit();
  writeTemperatureAtlasTiff(temperatureAtlasPath(path), tm);
}

void writeTexturedGlb(const std::string& path, const TexturedMesh& tm, const ColorScale& scale) {
  checkTextured(tm, path);
  using nlohmann::json;
  const std::size_t nv = tm.vertices.size();
  detail::GlbBuffer glb;
  json attributes = {{"POSITION", glb.addPositions(tm.vertices)}};
  std::vector<Eigen::Vector3f> normals(nv);
  for (std::size_t i = 0; i < nv; ++i) normals[i] = unitNormal(tm, i);
  attributes["NORMAL"] = glb.addAccessor(normals.data(), nv * 12, glb.kArrayBuffer, 5126, nv, "VEC3");
  std::vector<float> uv;
  uv.reserve(nv * 2);
  for (const auto& t : tm.uv) uv.insert(uv.end(), {t.x(), 1.f - t.y()});  // glTF: v runs down the image
  attributes["TEXCOORD_0"] = glb.addAccessor(uv.data(), nv * 8, glb.kArrayBuffer, 5126, nv, "VEC2");
  const int indices = glb.addTriangles(tm.triangles.data(), tm.triangles.size());
  const std::vector<std::uint8_t> png = colourAtlasPng(tm, scale);
  const int image_view = glb.addView(png.data(), png.size(), 0);

  json doc = {
      {"asset", {{"version", "2.0"}, {"generator", "ThermoMap"}}},
      {"extensionsUsed", {"KHR_materials_unlit"}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}, {"name", "thermographic_map"}}}},
      {"images", {{{"bufferView", image_view}, {"mimeType", "image/png"}, {"name", "thermal_atlas"}}}},
      {"samplers", {{{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33071}}}},
      {"textures", {{{"source", 0}, {"sampler", 0}}}},
      {"materials",
       {{{"name", "thermal"},
         {"doubleSided", true},
         {"extensions", {{"KHR_materials_unlit", json::object()}}},
         {"pbrMetallicRoughness",
          {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0}, {"roughnessFactor", 1}}}}}},
      {"meshes",
       {{{"name", "thermographic_map"},
         {"primitives", {{{"attributes", attributes}, {"indices", indices}, {"material", 0}, {"mode", 4}}}}}}},
      {"extras",
       {{"temperature_unit", "K"},
        {"temperature_atlas", fs::path(temperatureAtlasPath(path)).filename().string()},
        {"colormap", colormapName(scale.colormap)},
        {"range_k", {scale.lo_k, scale.hi_k}}}},
  };
  glb.write(path, std::move(doc));
  writeTemperatureAtlasTiff(temperatureAtlasPath(path), tm);
}

void writeTexturedMesh(const std::string& path, const TexturedMesh& tm, const ColorScale& scale) {
  const std::string ext = fileExtension(path);
  if (ext == "obj") return writeTexturedObj(path, tm, scale);
  if (ext == "glb") return writeTexturedGlb(path, tm, scale);
  throw InputError(path + ": a textured mesh is written as .obj or .glb, not '." + ext + "'");
}

}  // namespace thermomap
