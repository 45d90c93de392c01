#include "thermomap/mapping/writers.h"

#include "atomic_file.h"
#include "glb_buffer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "thermomap/io/png.h"
#include "thermomap/io/types.h"

namespace thermomap {
namespace fs = std::filesystem;

std::string fileExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

namespace {

// Writes into PATH.partial and renames on commit(), so a crash never leaves a truncated target.
using detail::AtomicFile;

void checkCloud(const ThermoCloud& c, const std::string& path) {
  if (c.temp_k.size() != c.xyz.size() || (!c.views.empty() && c.views.size() != c.xyz.size()))
    throw std::invalid_argument(path + ": cloud arrays differ in length");
}
void checkMesh(const ThermoMesh& m, const std::string& path) {
  const std::size_t n = m.vertices.size();
  if (m.temp_k.size() != n || (!m.normals.empty() && m.normals.size() != n) ||
      (!m.views.empty() && m.views.size() != n))
    throw std::invalid_argument(path + ": mesh vertex arrays differ in length");
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || std::size_t(t[k]) >= n) throw std::invalid_argument(path + ": triangle index out of range");
}

std::vector<Rgb8> colours(const std::vector<float>& temp_k, const ColorScale& scale) {
  std::vector<Rgb8> rgb(temp_k.size());
  scale.map(temp_k.data(), temp_k.size(), rgb.data());
  return rgb;
}

std::uint16_t viewsAt(const ThermoCloud& c, std::size_t i) { return c.views.empty() ? 0 : c.views[i]; }

// Streams n fixed-size binary records: fill(i, rec) writes record i into rec (rec_size bytes, zeroed), blocks
// of 8192 records go to the file; progress once per block.
template <typename Fill>
void writeRecords(AtomicFile& f, std::size_t n, std::size_t rec_size, const ProgressFn& progress, Fill&& fill) {
  constexpr std::size_t kBlock = 8192;
  std::vector<char> buf(rec_size * kBlock);
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    std::fill(buf.begin(), buf.begin() + std::ptrdiff_t(m * rec_size), 0);
    for (std::size_t k = 0; k < m; ++k) fill(b + k, buf.data() + k * rec_size);
    f.write(buf.data(), m * rec_size);
    if (progress) progress(double(b + m) / double(n));
  }
  if (progress) progress(1.0);
}

template <typename T>
void put(char* rec, std::size_t off, const T& v) {
  std::memcpy(rec + off, &v, sizeof(T));
}

// A binary little-endian PLY header: comments, then elements with their properties.
class PlyHeader {
 public:
  explicit PlyHeader(const std::string& comment) { h_ << "ply\nformat binary_little_endian 1.0\ncomment " << comment << "\n"; }
  PlyHeader& comment(const std::string& c) {
    h_ << "comment " << c << "\n";
    return *this;
  }
  PlyHeader& element(const char* name, std::size_t n) {
    h_ << "element " << name << " " << n << "\n";
    return *this;
  }
  PlyHeader& property(const char* type, std::initializer_list<const char*> names) {
    for (const char* n : names) h_ << "property " << type << " " << n << "\n";
    return *this;
  }
  PlyHeader& list(const char* count_type, const char* index_type, const char* name) {
    h_ << "property list " << count_type << " " << index_type << " " << name << "\n";
    return *this;
  }
  std::string str() const { return h_.str() + "end_header\n"; }

 private:
  std::ostringstream h_;
};

// The common frame of the binary cloud writers: checks, header, colours, records, atomic commit.
template <typename Fill>
void writeBinaryCloud(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                      const ProgressFn& progress, const std::string& header, std::size_t rec_size, Fill&& fill) {
  checkCloud(cloud, path);
  AtomicFile f(path);
  f.write(header.data(), header.size());
  const std::vector<Rgb8> rgb = colours(cloud.temp_k, scale);
  writeRecords(f, cloud.size(), rec_size, progress, [&](std::size_t i, char* rec) { fill(i, rgb[i], rec); });
  f.commit();
}

}  // namespace

// ---------------------------------------------------------------------------------------------- clouds

void writeCloudPly(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress) {
  std::ostringstream range;
  range << "temperature in kelvin (nan = not seen by the thermal camera); colormap " << colormapName(scale.colormap)
        << " " << scale.lo_k << " K to " << scale.hi_k << " K";
  const std::string header = PlyHeader("ThermoMap thermographic point cloud")
                                 .comment(range.str())
                                 .element("vertex", cloud.size())
                                 .property("float", {"x", "y", "z", "temperature"})
                                 .property("uchar", {"red", "green", "blue"})
                                 .property("ushort", {"view_count"})
                                 .str();
  writeBinaryCloud(path, cloud, scale, progress, header, 21, [&](std::size_t i, const Rgb8& c, char* rec) {
    std::memcpy(rec, cloud.xyz[i].data(), 12);
    put(rec, 12, cloud.temp_k[i]);
    std::memcpy(rec + 16, &c, 3);
    put(rec, 19, viewsAt(cloud, i));
  });
}

void writeCloudPcd(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress) {
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format (ThermoMap; temperature in kelvin)\nVERSION 0.7\n"
    << "FIELDS x y z temperature rgb view_count\nSIZE 4 4 4 4 4 2\nTYPE F F F F F U\nCOUNT 1 1 1 1 1 1\n"
    << "WIDTH " << cloud.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << cloud.size()
    << "\nDATA binary\n";
  writeBinaryCloud(path, cloud, scale, progress, h.str(), 22, [&](std::size_t i, const Rgb8& c, char* rec) {
    std::memcpy(rec, cloud.xyz[i].data(), 12);
    put(rec, 12, cloud.temp_k[i]);
    put(rec, 16, std::uint32_t(c.r) << 16 | std::uint32_t(c.g) << 8 | c.b);
    put(rec, 20, viewsAt(cloud, i));
  });
}

namespace {
void putFixed(std::vector<char>& b, std::size_t off, const std::string& s, std::size_t n) {
  std::memcpy(b.data() + off, s.data(), std::min(n, s.size()));
}
template <typename T>
void putAt(std::vector<char>& b, std::size_t off, T v) {
  std::memcpy(b.data() + off, &v, sizeof(T));
}
}  // namespace

void writeCloudLas(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress) {
  checkCloud(cloud, path);
  constexpr std::size_t kHeader = 375, kVlrHeader = 54, kDescriptor = 192, kBaseRecord = 36, kExtra = 6;
  constexpr std::size_t kRecord = kBaseRecord + kExtra;
  constexpr double kScale = 0.001;
  const std::size_t n = cloud.size();

  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  if (n > 0) {
    lo = hi = cloud.xyz[0].cast<double>();
    for (const auto& p : cloud.xyz) {
      lo = lo.cwiseMin(p.cast<double>());
      hi = hi.cwiseMax(p.cast<double>());
    }
  }
  const Eigen::Vector3d offset = (lo / 1.0).array().floor();
  if (((hi - offset) / kScale).maxCoeff() > 2.0e9)
    throw InputError(path + ": map extent too large for LAS 1 mm integer coordinates");

  // Header.
  std::vector<char> hdr(kHeader + kVlrHeader + 2 * kDescriptor, 0);
  putFixed(hdr, 0, "LASF", 4);
  putAt<std::uint16_t>(hdr, 4, 0);          // file source id
  putAt<std::uint16_t>(hdr, 6, 0x0010);     // global encoding: WKT (required for formats 6-10)
  hdr[24] = 1;
  hdr[25] = 4;
  putFixed(hdr, 26, "OTHER", 32);
  putFixed(hdr, 58, "ThermoMap", 32);
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  putAt<std::uint16_t>(hdr, 90, std::uint16_t(tm.tm_yday + 1));
  putAt<std::uint16_t>(hdr, 92, std::uint16_t(tm.tm_year + 1900));
  putAt<std::uint16_t>(hdr, 94, std::uint16_t(kHeader));
  putAt<std::uint32_t>(hdr, 96, std::uint32_t(kHeader + kVlrHeader + 2 * kDescriptor));
  putAt<std::uint32_t>(hdr, 100, 1);        // one VLR
  hdr[104] = 7;                             // point data record format
  putAt<std::uint16_t>(hdr, 105, std::uint16_t(kRecord));
  putAt<std::uint32_t>(hdr, 107, 0);        // legacy count: 0 for formats 6-10
  for (int k = 0; k < 3; ++k) putAt<double>(hdr, 131 + 8 * k, kScale);
  for (int k = 0; k < 3; ++k) putAt<double>(hdr, 155 + 8 * k, offset[k]);
  for (int k = 0; k < 3; ++k) {
    putAt<double>(hdr, 179 + 16 * k, hi[k]);
    putAt<double>(hdr, 187 + 16 * k, lo[k]);
  }
  putAt<std::uint64_t>(hdr, 227, 0);
  putAt<std::uint64_t>(hdr, 235, 0);
  putAt<std::uint32_t>(hdr, 243, 0);
  putAt<std::uint64_t>(hdr, 247, std::uint64_t(n));
  putAt<std::uint64_t>(hdr, 255, std::uint64_t(n));  // all points are first (single) returns

  // Extra-bytes VLR (user "LASF_Spec", record 4): two descriptors.
  std::size_t v = kHeader;
  putFixed(hdr, v + 2, "LASF_Spec", 16);
  putAt<std::uint16_t>(hdr, v + 18, 4);
  putAt<std::uint16_t>(hdr, v + 20, std::uint16_t(2 * kDescriptor));
  putFixed(hdr, v + 22, "Extra bytes", 32);
  auto descriptor = [&](std::size_t d, std::uint8_t type, std::uint8_t options, const std::string& name,
                        const std::string& desc) {
    hdr[d + 2] = char(type);
    hdr[d + 3] = char(options);
    putFixed(hdr, d + 4, name, 32);
    putFixed(hdr, d + 160, desc, 32);
  };
  const std::size_t d0 = kHeader + kVlrHeader;
  descriptor(d0, 9, 0x01, "temperature", "surface temperature in kelvin");
  putAt<float>(hdr, d0 + 40, std::numeric_limits<float>::quiet_NaN());  // no_data
  descriptor(d0 + kDescriptor, 3, 0, "view_count", "thermal views fused");

  writeBinaryCloud(path, cloud, scale, progress, std::string(hdr.begin(), hdr.end()), kRecord,
                   [&](std::size_t i, const Rgb8& c, char* rec) {
                     for (int k = 0; k < 3; ++k)
                       put(rec, 4 * std::size_t(k),
                           std::int32_t(std::llround((double(cloud.xyz[i][k]) - offset[k]) / kScale)));
                     rec[14] = 0x11;  // return 1 of 1
                     rec[16] = 0;     // classification: never classified
                     put(rec, 30, std::uint16_t(c.r * 257));
                     put(rec, 32, std::uint16_t(c.g * 257));
                     put(rec, 34, std::uint16_t(c.b * 257));
                     put(rec, 36, cloud.temp_k[i]);
                     put(rec, 40, viewsAt(cloud, i));
                   });
}

void writeCloudCsv(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                   const ProgressFn& progress) {
  checkCloud(cloud, path);
  AtomicFile f(path);
  auto& out = f.out();
  out << "x,y,z,temperature_k,temperature_c,red,green,blue,view_count\n";
  const std::vector<Rgb8> rgb = colours(cloud.temp_k, scale);
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / 100);
  char line[192];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& q = cloud.xyz[i];
    const float t = cloud.temp_k[i];
    int len;
    if (std::isfinite(t))
      len = std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%.3f,%.3f,%u,%u,%u,%u\n", q.x(), q.y(), q.z(), t,
                          t - kZeroCelsiusK, rgb[i].r, rgb[i].g, rgb[i].b, unsigned(viewsAt(cloud, i)));
    else
      len = std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,,,%u,%u,%u,%u\n", q.x(), q.y(), q.z(), rgb[i].r,
                          rgb[i].g, rgb[i].b, unsigned(viewsAt(cloud, i)));
    out.write(line, len);
    if (progress && i % step == 0) progress(double(i) / double(cloud.size()));
  }
  f.commit();
  if (progress) progress(1.0);
}

void writeCloud(const std::string& path, const ThermoCloud& cloud, const ColorScale& scale,
                const ProgressFn& progress) {
  const std::string ext = fileExtension(path);
  if (ext == "ply") return writeCloudPly(path, cloud, scale, progress);
  if (ext == "pcd") return writeCloudPcd(path, cloud, scale, progress);
  if (ext == "las") return writeCloudLas(path, cloud, scale, progress);
  if (ext == "csv") return writeCloudCsv(path, cloud, scale, progress);
  throw InputError(path + ": unknown cloud format '." + ext + "' (expected .ply, .pcd, .las or .csv)");
}

// ---------------------------------------------------------------------------------------------- meshes

void writeMeshPly(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale) {
  checkMesh(mesh, path);
  const bool normals = !mesh.normals.empty();
  PlyHeader h("ThermoMap thermographic mesh; temperature in kelvin");
  h.element("vertex", mesh.vertexCount()).property("float", {"x", "y", "z"});
  if (normals) h.property("float", {"nx", "ny", "nz"});
  h.property("uchar", {"red", "green", "blue"}).property("float", {"temperature"});
  h.element("face", mesh.triangleCount()).list("uchar", "int", "vertex_indices");
  AtomicFile f(path);
  const std::string header = h.str();
  f.write(header.data(), header.size());
  const std::vector<Rgb8> rgb = colours(mesh.temp_k, scale);
  const std::size_t n_off = normals ? 12 : 0;
  writeRecords(f, mesh.vertexCount(), 12 + n_off + 3 + 4, {}, [&](std::size_t i, char* rec) {
    std::memcpy(rec, mesh.vertices[i].data(), 12);
    if (normals) std::memcpy(rec + 12, mesh.normals[i].data(), 12);
    std::memcpy(rec + 12 + n_off, &rgb[i], 3);
    put(rec, 15 + n_off, mesh.temp_k[i]);
  });
  writeRecords(f, mesh.triangleCount(), 13, {}, [&](std::size_t i, char* rec) {
    rec[0] = 3;
    std::memcpy(rec + 1, mesh.triangles[i].data(), 12);
  });
  f.commit();
}

void writeMeshObj(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale) {
  checkMesh(mesh, path);
  const fs::path p(path);
  const std::string stem = p.stem().string();
  const std::string mtl_name = stem + ".mtl";
  const std::string tex_name = stem + "_colormap.png";
  const fs::path dir = p.parent_path();

  // Colormap strip (256 x 1), the texture the u coordinate indexes into.
  {
    const ColormapTable& table = colormapTable(scale.colormap);
    std::vector<std::uint8_t> strip(256 * 3 * 4);
    for (int y = 0; y < 4; ++y)
      for (int i = 0; i < 256; ++i) {
        ColorScale s = scale;
        const Rgb8 c = (scale.steps && *scale.steps >= 2)
                           ? s.map(scale.lo_k + (scale.hi_k - scale.lo_k) * (i + 0.5) / 256.0)
                           : table[i];
        std::memcpy(&strip[(std::size_t(y) * 256 + i) * 3], &c, 3);
      }
    writePngFile((dir / tex_name).string(), encodePngRgb8(strip.data(), 256, 4));
  }
  {
    AtomicFile m((dir / mtl_name).string());
    m.out() << "# ThermoMap material: colormap " << colormapName(scale.colormap) << ", " << scale.lo_k << " K to "
            << scale.hi_k << " K across u\nnewmtl thermal\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd "
            << tex_name << "\n";
    m.commit();
  }
  AtomicFile f(path);
  auto& out = f.out();
  out << "# ThermoMap thermographic mesh: vertex colours (v x y z r g b) and u = normalised temperature\n"
      << "mtllib " << mtl_name << "\nusemtl thermal\n";
  const std::vector<Rgb8> rgb = colours(mesh.temp_k, scale);
  char line[160];
  for (std::size_t i = 0; i < mesh.vertexCount(); ++i) {
    const auto& v = mesh.vertices[i];
    const int len = std::snprintf(line, sizeof line, "v %.5f %.5f %.5f %.4f %.4f %.4f\n", v.x(), v.y(), v.z(),
                                  rgb[i].r / 255.0, rgb[i].g / 255.0, rgb[i].b / 255.0);
    out.write(line, len);
  }
  for (std::size_t i = 0; i < mesh.vertexCount(); ++i) {
    double u = scale.normalised(mesh.temp_k[i]);
    if (std::isnan(u)) u = 0.0;
    u = (0.5 + u * 255.0) / 256.0;  // texel centres
    const int len = std::snprintf(line, sizeof line, "vt %.5f 0.5\n", u);
    out.write(line, len);
  }
  const bool normals = !mesh.normals.empty();
  if (normals)
    for (const auto& n : mesh.normals) {
      const int len = std::snprintf(line, sizeof line, "vn %.4f %.4f %.4f\n", n.x(), n.y(), n.z());
      out.write(line, len);
    }
  for (const auto& t : mesh.triangles) {
    const int a = t[0] + 1, b = t[1] + 1, c = t[2] + 1;
    const int len = normals ? std::snprintf(line, sizeof line, "f %d/%d/%d %d/%d/%d %d/%d/%d\n", a, a, a, b, b, b, c, c, c)
                            : std::snprintf(line, sizeof line, "f %d/%d %d/%d %d/%d\n", a, a, b, b, c, c);
    out.write(line, len);
  }
  f.commit();
}

void writeMeshGlb(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale) {
  checkMesh(mesh, path);
  using nlohmann::json;
  const std::size_t nv = mesh.vertexCount();
  detail::GlbBuffer glb;
  json attributes = {{"POSITION", glb.addPositions(mesh.vertices)}};
  if (!mesh.normals.empty()) {
    std::vector<Eigen::Vector3f> unit(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const Eigen::Vector3f& n = mesh.normals[i];
      unit[i] = n.norm() > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f(0, 0, 1);
    }
    attributes["NORMAL"] = glb.addAccessor(unit.data(), nv * 12, glb.kArrayBuffer, 5126, nv, "VEC3");
  }
  std::vector<std::uint8_t> rgba;
  rgba.reserve(nv * 4);
  for (const auto& c : colours(mesh.temp_k, scale)) rgba.insert(rgba.end(), {c.r, c.g, c.b, 255});
  attributes["COLOR_0"] =
      glb.addAccessor(rgba.data(), nv * 4, glb.kArrayBuffer, 5121, nv, "VEC4", {{"normalized", true}});
  attributes["_TEMPERATURE"] = glb.addAccessor(mesh.temp_k.data(), nv * 4, glb.kArrayBuffer, 5126, nv, "SCALAR");
  const int indices = glb.addTriangles(mesh.triangles.data(), mesh.triangleCount());

  json doc = {
      {"asset", {{"version", "2.0"}, {"generator", "ThermoMap"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}, {"name", "thermographic_map"}}}},
      {"materials",
       {{{"name", "thermal"},
         {"doubleSided", true},
         {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0}, {"roughnessFactor", 1}}}}}},
      {"meshes",
       {{{"name", "thermographic_map"},
         {"primitives", {{{"attributes", attributes}, {"indices", indices}, {"material", 0}, {"mode", 4}}}}}}},
      {"extras",
       {{"temperature_unit", "K"},
        {"colormap", colormapName(scale.colormap)},
        {"range_k", {scale.lo_k, scale.hi_k}}}},
  };
  glb.write(path, std::move(doc));
}

void writeMesh(const std::string& path, const ThermoMesh& mesh, const ColorScale& scale) {
  const std::string ext = fileExtension(path);
  if (ext == "ply") return writeMeshPly(path, mesh, scale);
  if (ext == "obj") return writeMeshObj(path, mesh, scale);
  if (ext == "glb") return writeMeshGlb(path, mesh, scale);
  throw InputError(path + ": unknown mesh format '." + ext + "' (expected .ply, .obj or .glb)");
}

// ------------------------------------------------------------------------------------------ trajectories

void exportTrajectoryTum(const std::string& path, const std::vector<TimedPose>& poses) {
  AtomicFile f(path);
  auto& out = f.out();
  out << "# timestamp tx ty tz qx qy qz qw (T_world_cam)\n";
  char line[256];
  for (const auto& p : poses) {
    const Eigen::Quaterniond& q = p.T_world_cam.so3().quaternion();
    const Vec3& t = p.T_world_cam.translation();
    const int len = std::snprintf(line, sizeof line, "%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n",
                                  double(p.stamp_ns) * 1e-9, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    out.write(line, len);
  }
  f.commit();
}

void exportTrajectoryKitti(const std::string& path, const std::vector<TimedPose>& poses) {
  AtomicFile f(path);
  auto& out = f.out();
  char line[320];
  for (const auto& p : poses) {
    const Eigen::Matrix<double, 3, 4> m = p.T_world_cam.matrix3x4();
    int len = 0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        len += std::snprintf(line + len, sizeof line - len, (r == 2 && c == 3) ? "%.9e\n" : "%.9e ", m(r, c));
    out.write(line, len);
  }
  f.commit();
}

void exportTrajectory(const std::string& path, const std::vector<TimedPose>& poses) {
  const std::string ext = fileExtension(path);
  if (ext == "tum" || ext == "txt") return exportTrajectoryTum(path, poses);
  if (ext == "kitti") return exportTrajectoryKitti(path, poses);
  throw InputError(path + ": unknown trajectory format '." + ext + "' (expected .tum, .txt or .kitti)");
}

}  // namespace thermomap
