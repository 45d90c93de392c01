// Every exported format is read back by an independent reader: PCL for PLY/PCD clouds and PLY meshes,
// assimp for OBJ and glTF binary, a byte-level check against the LAS 1.4 specification (R15) for LAS.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

#include "thermomap/io/types.h"
#include "thermomap/mapping/writers.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("tm_mapping_writers_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

ThermoCloud makeCloud() {
  ThermoCloud c;
  for (int i = 0; i < 500; ++i) {
    const float x = 10.f + 0.01f * i, y = -3.f + 0.02f * (i % 37), z = 1.5f + 0.001f * (i % 11);
    const float t = (i % 50 == 7) ? std::numeric_limits<float>::quiet_NaN() : 275.f + 0.05f * i;
    c.push_back({x, y, z}, t, std::uint16_t(i % 9));
  }
  return c;
}

// A unit cube with 8 vertices, 12 triangles, outward normals per vertex.
ThermoMesh makeMesh() {
  ThermoMesh m;
  for (int i = 0; i < 8; ++i) {
    Eigen::Vector3f v(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1));
    m.vertices.push_back(v + Eigen::Vector3f(2, 3, 4));
    m.normals.push_back((v - Eigen::Vector3f::Constant(0.5f)).normalized());
    m.temp_k.push_back(280.f + 2.5f * i);
    m.views.push_back(std::uint16_t(i));
  }
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

std::vector<char> readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
template <typename T>
T at(const std::vector<char>& b, std::size_t off) {
  T v;
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

const pcl::PCLPointField* field(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}

void expectSameFloat(float expected, float got, const std::string& what) {
  if (std::isnan(expected))
    EXPECT_TRUE(std::isnan(got)) << what;
  else
    EXPECT_FLOAT_EQ(expected, got) << what;
}

}  // namespace

TEST(Writers, CloudPlyReadByPcl) {
  const ThermoCloud c = makeCloud();
  const ColorScale s = ColorScale::fixed(Colormap::Iron, 275.0, 300.0);
  const fs::path p = tmpDir("ply") / "cloud.ply";
  double last_progress = -1;
  writeCloud(p.string(), c, s, [&](double f) { last_progress = f; });
  EXPECT_DOUBLE_EQ(last_progress, 1.0);
  EXPECT_FALSE(fs::exists(p.string() + ".partial"));

  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPLYFile(p.string(), blob), 0);
  ASSERT_EQ(blob.width * blob.height, c.size());
  const auto* ft = field(blob, "temperature");
  const auto* fv = field(blob, "view_count");
  ASSERT_TRUE(ft);
  ASSERT_TRUE(fv);
  pcl::PointCloud<pcl::PointXYZRGB> xyzrgb;
  pcl::fromPCLPointCloud2(blob, xyzrgb);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_FLOAT_EQ(xyzrgb[i].x, c.xyz[i].x());
    EXPECT_FLOAT_EQ(xyzrgb[i].z, c.xyz[i].z());
    const Rgb8 e = s.map(c.temp_k[i]);
    EXPECT_EQ(xyzrgb[i].r, e.r);
    EXPECT_EQ(xyzrgb[i].g, e.g);
    EXPECT_EQ(xyzrgb[i].b, e.b);
    float t;
    std::memcpy(&t, &blob.data[i * blob.point_step + ft->offset], 4);
    expectSameFloat(c.temp_k[i], t, "temperature " + std::to_string(i));
    std::uint16_t v;
    std::memcpy(&v, &blob.data[i * blob.point_step + fv->offset], 2);
    EXPECT_EQ(v, c.views[i]);
  }
}

TEST(Writers, CloudPcdReadByPcl) {
  const ThermoCloud c = makeCloud();
  const ColorScale s = ColorScale::fixed(Colormap::Turbo, 275.0, 300.0);
  const fs::path p = tmpDir("pcd") / "cloud.pcd";
  writeCloud(p.string(), c, s);
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(p.string(), blob), 0);
  ASSERT_EQ(blob.width * blob.height, c.size());
  const auto* ft = field(blob, "temperature");
  const auto* fv = field(blob, "view_count");
  ASSERT_TRUE(ft && fv);
  EXPECT_EQ(fv->datatype, pcl::PCLPointField::UINT16);
  pcl::PointCloud<pcl::PointXYZRGB> xyzrgb;
  pcl::fromPCLPointCloud2(blob, xyzrgb);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_FLOAT_EQ(xyzrgb[i].y, c.xyz[i].y());
    const Rgb8 e = s.map(c.temp_k[i]);
    EXPECT_EQ(xyzrgb[i].r, e.r);
    EXPECT_EQ(xyzrgb[i].b, e.b);
    float t;
    std::memcpy(&t, &blob.data[i * blob.point_step + ft->offset], 4);
    expectSameFloat(c.temp_k[i], t, "temperature");
    std::uint16_t v;
    std::memcpy(&v, &blob.data[i * blob.point_step + fv->offset], 2);
    EXPECT_EQ(v, c.views[i]);
  }
}

// LAS 1.4 R15: public header block 375 bytes, extra-bytes VLR (LASF_Spec / 4, 192-byte descriptors),
// point data record format 7 (36 bytes) followed by the extra bytes.
TEST(Writers, CloudLasFollowsSpecification) {
  const ThermoCloud c = makeCloud();
  const ColorScale s = ColorScale::fixed(Colormap::Balance, 275.0, 300.0);
  const fs::path p = tmpDir("las") / "cloud.las";
  writeCloud(p.string(), c, s);
  const std::vector<char> b = readAll(p);
  ASSERT_GE(b.size(), 375u);
  EXPECT_EQ(std::string(b.data(), 4), "LASF");
  EXPECT_EQ(b[24], 1);
  EXPECT_EQ(b[25], 4);
  EXPECT_EQ(at<std::uint16_t>(b, 94), 375);                    // header size
  const std::uint32_t offset_to_points = at<std::uint32_t>(b, 96);
  EXPECT_EQ(at<std::uint32_t>(b, 100), 1u);                     // VLR count
  EXPECT_EQ(std::uint8_t(b[104]), 7);                          // PDRF
  const std::uint16_t rec_len = at<std::uint16_t>(b, 105);
  EXPECT_EQ(rec_len, 36 + 4 + 2);
  EXPECT_EQ(at<std::uint32_t>(b, 107), 0u);                     // legacy count 0 for PDRF 7
  EXPECT_EQ(at<std::uint64_t>(b, 247), c.size());               // number of point records
  EXPECT_EQ(at<std::uint64_t>(b, 255), c.size());               // by return [0]
  EXPECT_TRUE(at<std::uint16_t>(b, 6) & 0x10);                  // WKT bit required for PDRF 6-10
  const double sx = at<double>(b, 131), sy = at<double>(b, 139), sz = at<double>(b, 147);
  const double ox = at<double>(b, 155), oy = at<double>(b, 163), oz = at<double>(b, 171);
  const double max_x = at<double>(b, 179), min_x = at<double>(b, 187);
  EXPECT_NEAR(min_x, 10.0, 1e-6);
  EXPECT_NEAR(max_x, 10.0 + 0.01 * 499, 1e-4);
  // VLR header at 375.
  EXPECT_EQ(std::string(b.data() + 375 + 2), "LASF_Spec");
  EXPECT_EQ(at<std::uint16_t>(b, 375 + 18), 4);
  const std::uint16_t vlr_len = at<std::uint16_t>(b, 375 + 20);
  ASSERT_EQ(vlr_len % 192, 0);
  ASSERT_EQ(vlr_len / 192, 2);
  EXPECT_EQ(offset_to_points, 375u + 54u + vlr_len);
  const std::size_t d0 = 375 + 54;
  EXPECT_EQ(std::uint8_t(b[d0 + 2]), 9);  // float
  EXPECT_EQ(std::string(b.data() + d0 + 4), "temperature");
  EXPECT_EQ(std::uint8_t(b[d0 + 192 + 2]), 3);  // unsigned short
  EXPECT_EQ(std::string(b.data() + d0 + 192 + 4), "view_count");
  ASSERT_EQ(b.size(), offset_to_points + c.size() * rec_len);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::size_t r = offset_to_points + i * rec_len;
    EXPECT_NEAR(at<std::int32_t>(b, r) * sx + ox, c.xyz[i].x(), 6e-4);
    EXPECT_NEAR(at<std::int32_t>(b, r + 4) * sy + oy, c.xyz[i].y(), 6e-4);
    EXPECT_NEAR(at<std::int32_t>(b, r + 8) * sz + oz, c.xyz[i].z(), 6e-4);
    EXPECT_EQ(std::uint8_t(b[r + 14]) & 0x0f, 1);  // return number 1
    EXPECT_EQ(std::uint8_t(b[r + 14]) >> 4, 1);    // of 1
    const Rgb8 e = s.map(c.temp_k[i]);
    EXPECT_EQ(at<std::uint16_t>(b, r + 30) >> 8, e.r);
    EXPECT_EQ(at<std::uint16_t>(b, r + 32) >> 8, e.g);
    EXPECT_EQ(at<std::uint16_t>(b, r + 34) >> 8, e.b);
    expectSameFloat(c.temp_k[i], at<float>(b, r + 36), "temperature");
    EXPECT_EQ(at<std::uint16_t>(b, r + 40), c.views[i]);
  }
}

TEST(Writers, CloudCsvParses) {
  const ThermoCloud c = makeCloud();
  const ColorScale s;
  const fs::path p = tmpDir("csv") / "cloud.csv";
  writeCloud(p.string(), c, s);
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x,y,z,temperature_k,temperature_c,red,green,blue,view_count");
  std::size_t i = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, ',')) cols.push_back(col);
    if (line.back() == ',') cols.push_back("");
    ASSERT_EQ(cols.size(), 9u) << line;
    EXPECT_NEAR(std::stod(cols[0]), c.xyz[i].x(), 1e-4);
    if (std::isnan(c.temp_k[i])) {
      EXPECT_TRUE(cols[3].empty());
    } else {
      EXPECT_NEAR(std::stod(cols[3]), c.temp_k[i], 1e-3);
      EXPECT_NEAR(std::stod(cols[4]), c.temp_k[i] - 273.15, 1e-3);
    }
    EXPECT_EQ(std::stoi(cols[8]), c.views[i]);
    ++i;
  }
  EXPECT_EQ(i, c.size());
}

TEST(Writers, UnknownExtensionIsInputError) {
  const ThermoCloud c = makeCloud();
  EXPECT_THROW(writeCloud((tmpDir("bad") / "x.xyz").string(), c, ColorScale{}), InputError);
  EXPECT_THROW(writeMesh((tmpDir("bad") / "x.stl").string(), makeMesh(), ColorScale{}), InputError);
  EXPECT_THROW(writeCloud("/proc/definitely/not/writable.ply", c, ColorScale{}), InputError);
}

TEST(Writers, MeshPlyReadByPcl) {
  const ThermoMesh m = makeMesh();
  const ColorScale s = ColorScale::fixed(Colormap::Iron, 280.0, 300.0);
  const fs::path p = tmpDir("meshply") / "mesh.ply";
  writeMesh(p.string(), m, s);
  pcl::PolygonMesh pm;
  ASSERT_EQ(pcl::io::loadPLYFile(p.string(), pm), 0);
  ASSERT_EQ(pm.polygons.size(), m.triangleCount());
  for (std::size_t i = 0; i < m.triangleCount(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(int(pm.polygons[i].vertices[k]), m.triangles[i][k]);
  ASSERT_EQ(pm.cloud.width * pm.cloud.height, m.vertexCount());
  ASSERT_TRUE(field(pm.cloud, "temperature"));
  pcl::PointCloud<pcl::PointXYZRGBNormal> v;
  pcl::fromPCLPointCloud2(pm.cloud, v);
  for (std::size_t i = 0; i < m.vertexCount(); ++i) {
    EXPECT_FLOAT_EQ(v[i].x, m.vertices[i].x());
    EXPECT_NEAR(v[i].normal_z, m.normals[i].z(), 1e-6);
    EXPECT_EQ(v[i].r, s.map(m.temp_k[i]).r);
    float t;
    std::memcpy(&t, &pm.cloud.data[i * pm.cloud.point_step + field(pm.cloud, "temperature")->offset], 4);
    EXPECT_FLOAT_EQ(t, m.temp_k[i]);
  }
}

TEST(Writers, MeshObjReadByAssimp) {
  const ThermoMesh m = makeMesh();
  const ColorScale s = ColorScale::fixed(Colormap::Turbo, 280.0, 300.0);
  const fs::path d = tmpDir("obj");
  writeMesh((d / "mesh.obj").string(), m, s);
  EXPECT_TRUE(fs::exists(d / "mesh.mtl"));
  EXPECT_TRUE(fs::exists(d / "mesh_colormap.png"));
  Assimp::Importer importer;
  const aiScene* sc = importer.ReadFile((d / "mesh.obj").string(), aiProcess_JoinIdenticalVertices);
  ASSERT_TRUE(sc) << importer.GetErrorString();
  ASSERT_EQ(sc->mNumMeshes, 1u);
  const aiMesh* am = sc->mMeshes[0];
  EXPECT_EQ(am->mNumFaces, m.triangleCount());
  ASSERT_TRUE(am->HasVertexColors(0));
  ASSERT_TRUE(am->HasTextureCoords(0));
  // Every imported vertex matches one of ours in position, colour and texture coordinate.
  for (unsigned i = 0; i < am->mNumVertices; ++i) {
    const aiVector3D& pv = am->mVertices[i];
    int match = -1;
    for (std::size_t k = 0; k < m.vertexCount(); ++k)
      if ((Eigen::Vector3f(pv.x, pv.y, pv.z) - m.vertices[k]).norm() < 1e-4f) match = int(k);
    ASSERT_GE(match, 0);
    const Rgb8 e = s.map(m.temp_k[match]);
    EXPECT_NEAR(am->mColors[0][i].r * 255.0, e.r, 0.6);
    EXPECT_NEAR(am->mColors[0][i].g * 255.0, e.g, 0.6);
    EXPECT_NEAR(am->mTextureCoords[0][i].x, (0.5 + 255.0 * s.normalised(m.temp_k[match])) / 256.0, 1e-4);
  }
  const aiMaterial* mat = sc->mMaterials[am->mMaterialIndex];
  aiString tex;
  ASSERT_EQ(mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex), aiReturn_SUCCESS);
  EXPECT_EQ(std::string(tex.C_Str()), "mesh_colormap.png");
}

TEST(Writers, MeshGlbReadByAssimp) {
  const ThermoMesh m = makeMesh();
  const ColorScale s = ColorScale::fixed(Colormap::Balance, 280.0, 300.0);
  const fs::path p = tmpDir("glb") / "mesh.glb";
  writeMesh(p.string(), m, s);
  const std::vector<char> b = readAll(p);
  ASSERT_GE(b.size(), 20u);
  EXPECT_EQ(std::string(b.data(), 4), "glTF");
  EXPECT_EQ(at<std::uint32_t>(b, 4), 2u);
  EXPECT_EQ(at<std::uint32_t>(b, 8), b.size());
  EXPECT_EQ(at<std::uint32_t>(b, 12) % 4, 0u);
  Assimp::Importer importer;
  const aiScene* sc = importer.ReadFile(p.string(), 0);
  ASSERT_TRUE(sc) << importer.GetErrorString();
  ASSERT_EQ(sc->mNumMeshes, 1u);
  const aiMesh* am = sc->mMeshes[0];
  ASSERT_EQ(am->mNumVertices, m.vertexCount());
  ASSERT_EQ(am->mNumFaces, m.triangleCount());
  ASSERT_TRUE(am->HasVertexColors(0));
  ASSERT_TRUE(am->HasNormals());
  for (unsigned i = 0; i < am->mNumVertices; ++i) {
    EXPECT_FLOAT_EQ(am->mVertices[i].x, m.vertices[i].x());
    EXPECT_FLOAT_EQ(am->mVertices[i].z, m.vertices[i].z());
    const Rgb8 e = s.map(m.temp_k[i]);
    EXPECT_NEAR(am->mColors[0][i].r * 255.0, e.r, 0.6);
    EXPECT_NEAR(am->mColors[0][i].b * 255.0, e.b, 0.6);
  }
  for (unsigned f = 0; f < am->mNumFaces; ++f) {
    ASSERT_EQ(am->mFaces[f].mNumIndices, 3u);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(int(am->mFaces[f].mIndices[k]), m.triangles[f][k]);
  }
}

TEST(Writers, TrajectoriesTumAndKitti) {
  std::vector<TimedPose> poses;
  for (int i = 0; i < 20; ++i)
    poses.push_back({1'700'000'000'000'000'000LL + i * 33'333'333LL,
                     SE3::fromXYZRPY(0.1 * i, -0.05 * i, 1.0, 0.01 * i, 0.02, -0.03 * i)});
  const fs::path d = tmpDir("traj");
  exportTrajectory((d / "t.tum").string(), poses);
  exportTrajectory((d / "t.kitti").string(), poses);
  std::ifstream tum(d / "t.tum");
  std::string line;
  std::size_t i = 0;
  while (std::getline(tum, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y, z, qx, qy, qz, qw;
    ASSERT_TRUE(ss >> t >> x >> y >> z >> qx >> qy >> qz >> qw);
    EXPECT_NEAR(t, poses[i].stamp_ns * 1e-9, 1e-6);
    EXPECT_NEAR(x, poses[i].T_world_cam.translation().x(), 1e-6);
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    EXPECT_NEAR(std::abs(q.dot(poses[i].T_world_cam.so3().quaternion())), 1.0, 1e-8);
    ++i;
  }
  EXPECT_EQ(i, poses.size());
  std::ifstream kitti(d / "t.kitti");
  i = 0;
  while (std::getline(kitti, line)) {
    std::istringstream ss(line);
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) ASSERT_TRUE(ss >> m(r, c));
    EXPECT_LT((m - poses[i].T_world_cam.matrix3x4()).cwiseAbs().maxCoeff(), 1e-8);
    ++i;
  }
  EXPECT_EQ(i, poses.size());
}
