// The TSDF mesh and its thermal texture atlas on short simulated sessions (fast camera, ground-truth poses),
// against the simulator's ray-cast truth; the written files read back by independent readers (assimp, libtiff);
// loop-corrected poses give one wall, not two; bad input gets a clear message.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <assimp/Importer.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mesh_metrics.h"
#include "mesh_scenes.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/textured_writers.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

using meshscenes::kFacade;
using meshscenes::kRoom;
using meshscenes::kTunnel;
using meshscenes::simulateYaml;
using meshscenes::tempDir;

MapBuilder builderOf(const simmap::SimMap& m) {
  MapBuilder b(m.setup.calibration());
  for (const auto& kf : m.keyframes) b.addKeyframe(kf);
  return b;
}

MeshParams tsdfParams() {
  MeshParams mp;
  mp.method = MeshMethod::Tsdf;
  return mp;
}

void print(const char* what, const meshq::Quality& q) {
  std::printf("%s: %zu vertices, %zu triangles; covered %.1f%%, largest piece %.1f%%, median surface distance %.2f mm, "
              "invented %.2f%%, texel median error %.3f K (%zu samples)\n",
              what, q.vertices, q.triangles, 100 * q.covered, 100 * q.largest_piece, 1000 * q.median_vertex_m,
              100 * q.invented, q.texel_median_err_k, q.texel_samples);
  for (const auto& [name, g] : q.groups)
    std::printf("  %-10s %5.1f%% of the seen area: covered %.1f%%, largest piece %.1f%%\n", name.c_str(),
                100 * g.area_fraction, 100 * g.covered, 100 * g.largest_piece);
}

}  // namespace

TEST(TsdfMesh, RoomIsCompleteAccurateAndTextured) {
  const simmap::SimMap m = simulateYaml("room", kRoom, 8.0);
  ASSERT_GE(m.keyframes.size(), 15u);
  const MapBuilder builder = builderOf(m);
  const ThermoMesh mesh = buildMesh(builder, tsdfParams());
  AtlasReport rep;
  const TexturedMesh tex = buildTextureAtlas(mesh, builder, {}, {}, &rep);
  const meshq::Quality q = meshq::measure(m, mesh, &tex);
  print("room (tsdf)", q);
  EXPECT_GE(q.covered, 0.90);
  // The walls are one piece. Floor and ceiling near the sensor are outside the VLP-16's +-15 deg (seen by the
  // camera, never by the LiDAR), so they are not asked to be.
  EXPECT_GE(q.groups.at("wall").largest_piece, 0.90);
  EXPECT_LE(q.median_vertex_m, 0.02);
  EXPECT_LE(q.invented, 0.01);
  EXPECT_LE(q.texel_median_err_k, 0.3);
  EXPECT_GE(q.texel_samples, 0.9 * double(q.covered_samples));  // what the camera saw is textured
  EXPECT_LE(rep.texel_m, 0.01 + 1e-9);
}

TEST(TsdfMesh, TunnelSegmentIsCompleteAndAccurate) {
  const simmap::SimMap m = simulateYaml("tunnel", kTunnel, 7.0);
  const MapBuilder builder = builderOf(m);
  const ThermoMesh mesh = buildMesh(builder, tsdfParams());
  const meshq::Quality q = meshq::measure(m, mesh, nullptr);
  print("tunnel segment (tsdf)", q);
  // The 90% target (96% reached). Lone rings on the ceiling and the floor take their plane from the coarse
  // fit; without it they were left out (a line's PCA normal is arbitrary) and the ceiling stayed 67% covered.
  EXPECT_GE(q.covered, 0.90);
  EXPECT_GE(q.groups.at("concrete").largest_piece, 0.90);  // the walls, one piece
  EXPECT_GE(q.groups.at("face").largest_piece, 0.90);      // the end face
  EXPECT_GE(q.groups.at("ceiling").largest_piece, 0.90);
  // The floor between 4.2 and 6.7 m is hit by no LiDAR ray (the -15 deg ring reaches the floor 5.2 m from
  // the walker, who walks from 1 to 9.4 m): without gap filling 78% of it was one piece; the fill closes it
  // between the parts seen from behind and from ahead (docs/mapping.md).
  EXPECT_GE(q.groups.at("floor").largest_piece, 0.90);
  EXPECT_LE(q.median_vertex_m, 0.02);
  EXPECT_LE(q.invented, 0.01);
  MeshParams no_fill = tsdfParams();
  no_fill.tsdf.fill_gap_m = 0;
  const meshq::Quality q0 = meshq::measure(m, buildMesh(builder, no_fill), nullptr);
  print("tunnel segment (tsdf, no gap filling)", q0);
  EXPECT_LT(q0.groups.at("floor").largest_piece, 0.85);  // what the fill adds
}

// An opening the LiDAR looks through stays open: the gap filling would close the 1.8 m between the two
// wall pieces (one plane on both sides), but rays cross the filled voxels, so those runs are dropped.
TEST(TsdfMesh, GapFillingLeavesAnOpeningTheLidarSawThroughOpen) {
  const simmap::SimMap m = simulateYaml("opening", meshscenes::openingYaml(), 3.4);
  const MapBuilder builder = builderOf(m);
  MeshReport rep;
  const ThermoMesh mesh = buildMesh(builder, tsdfParams(), {}, &rep);
  double in_opening = 0, wall = 0;
  for (const auto& f : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[std::size_t(f[0])], b = mesh.vertices[std::size_t(f[1])],
                          c = mesh.vertices[std::size_t(f[2])];
    const Eigen::Vector3f centre = (a + b + c) / 3.f;
    const double area = 0.5 * double((b - a).cross(c - a).norm());
    if (std::abs(centre.x() - 6.f) > 0.2f || centre.z() < 0.3f || centre.z() > 3.8f) continue;
    if (std::abs(centre.y()) < 0.7f) in_opening += area;
    else if (std::abs(centre.y()) > 1.1f && std::abs(centre.y()) < 3.f) wall += area;
  }
  std::printf("opening: %zu gap runs, %zu crossed by rays, %zu voxels filled; mesh in the opening %.3f m^2, on the "
              "wall beside it %.2f m^2\n",
              rep.tsdf.fill_runs, rep.tsdf.fill_runs_crossed, rep.tsdf.filled_voxels, in_opening, wall);
  EXPECT_GT(rep.tsdf.fill_runs_crossed, 0u);
  EXPECT_GT(wall, 5.0);
  EXPECT_LT(in_opening, 0.05);
  const meshq::Quality q = meshq::measure(m, mesh, nullptr);
  EXPECT_LE(q.invented, 0.01);
}

// The painted stripe's contrast in the atlas, across the stripe at 5 m, against the true contrast.
TEST(TsdfMesh, FacadeStripeKeepsItsContrastInTheAtlas) {
  const simmap::SimMap m = simulateYaml("facade", kFacade, 3.4);
  const MapBuilder builder = builderOf(m);
  const ThermoMesh mesh = buildMesh(builder, tsdfParams());
  AtlasReport rep;
  const TexturedMesh tex = buildTextureAtlas(mesh, builder, {}, {}, &rep);
  const meshscenes::StripeContrast c = meshscenes::facadeStripeContrast(m, mesh, tex);
  const double true_contrast = c.true_k, atlas_contrast = c.atlas_k;
  const Vec3 o = c.origin;
  std::printf("facade stripe at %.2f m: true contrast %.3f K, atlas %.3f K (%.1f%%); atlas %dx%d, texel %.4f m\n",
              6.0 - o.x(), true_contrast, atlas_contrast, 100 * atlas_contrast / true_contrast, tex.width, tex.height,
              rep.texel_m);
  ASSERT_GT(true_contrast, 2.0);
  EXPECT_GE(atlas_contrast, 0.8 * true_contrast);
  EXPECT_LE(rep.texel_m, 0.01 + 1e-9);
  // Accuracy: the mesh overhangs the ends of the scene's quads (the wall's sides, the ground's edges, the
  // wall's foot) by 2-4 cm, which the distance measure finds through its probes beside each point (it gave
  // 1 m there before, 1.38% "invented").
  const meshq::Quality q = meshq::measure(m, mesh, &tex);
  print("facade (tsdf)", q);
  EXPECT_LE(q.median_vertex_m, 0.02);
  EXPECT_LE(q.invented, 0.01);
}

// OBJ (+MTL+PNG) and GLB (embedded PNG) through assimp, the float atlas through libtiff.
TEST(TsdfMesh, WrittenFilesReadBackWithIndependentReaders) {
  const simmap::SimMap m = simulateYaml("facade", kFacade, 1.6);
  const MapBuilder builder = builderOf(m);
  const ThermoMesh mesh = buildMesh(builder, tsdfParams());
  const TexturedMesh tex = buildTextureAtlas(mesh, builder);
  ASSERT_GT(tex.triangles.size(), 100u);
  const fs::path dir = tempDir("files");
  const ColorScale scale = ColorScale::fixed(Colormap::Iron, kZeroCelsiusK + 10, kZeroCelsiusK + 20);
  writeTexturedMesh((dir / "m.obj").string(), tex, scale);
  writeTexturedMesh((dir / "m.glb").string(), tex, scale);
  EXPECT_THROW(writeTexturedMesh((dir / "m.ply").string(), tex, scale), InputError);

  for (const char* name : {"m.obj", "m.glb"}) {
    Assimp::Importer imp;
    const aiScene* s = imp.ReadFile((dir / name).string(), aiProcess_JoinIdenticalVertices);
    ASSERT_NE(s, nullptr) << name << ": " << imp.GetErrorString();
    ASSERT_EQ(s->mNumMeshes, 1u) << name;
    const aiMesh* am = s->mMeshes[0];
    EXPECT_EQ(am->mNumFaces, tex.triangles.size()) << name;
    ASSERT_TRUE(am->HasTextureCoords(0)) << name;
    const aiMaterial* mat = s->mMaterials[am->mMaterialIndex];
    aiString tpath;
    ASSERT_EQ(mat->GetTexture(aiTextureType_DIFFUSE, 0, &tpath), aiReturn_SUCCESS) << name;
    if (std::string(name) == "m.obj") {
      EXPECT_EQ(std::string(tpath.C_Str()), "m_atlas.png");
      EXPECT_TRUE(fs::exists(dir / "m_atlas.png"));
    } else {
      const aiTexture* t = s->GetEmbeddedTexture(tpath.C_Str());
      ASSERT_NE(t, nullptr) << "GLB texture is not embedded: " << tpath.C_Str();
      EXPECT_EQ(std::string(t->achFormatHint), "png");
    }
    // Texture coordinates in [0, 1] and, at the first face, where the writer put them (both readers flip to
    // the bottom-left convention).
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
      ASSERT_GE(am->mTextureCoords[0][i].x, 0.f);
      ASSERT_LE(am->mTextureCoords[0][i].x, 1.f);
      ASSERT_GE(am->mTextureCoords[0][i].y, 0.f);
      ASSERT_LE(am->mTextureCoords[0][i].y, 1.f);
    }
    const unsigned v0 = am->mFaces[0].mIndices[0];
    const Eigen::Vector3f p0(am->mVertices[v0].x, am->mVertices[v0].y, am->mVertices[v0].z);
    const Eigen::Vector3i& t0 = tex.triangles[0];
    bool found = false;
    for (int k = 0; k < 3; ++k)
      if ((tex.vertices[std::size_t(t0[k])] - p0).norm() < 1e-3f) {
        EXPECT_NEAR(am->mTextureCoords[0][v0].x, tex.uv[std::size_t(t0[k])].x(), 1e-5) << name;
        EXPECT_NEAR(am->mTextureCoords[0][v0].y, tex.uv[std::size_t(t0[k])].y(), 1e-5) << name;
        found = true;
      }
    EXPECT_TRUE(found) << name;
  }

  for (const char* name : {"m_temperature.tif"}) {
    TIFF* t = TIFFOpen((dir / name).string().c_str(), "r");
    ASSERT_NE(t, nullptr);
    std::uint32_t w = 0, h = 0;
    std::uint16_t bps = 0, fmt = 0, spp = 0;
    TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(t, TIFFTAG_IMAGELENGTH, &h);
    TIFFGetField(t, TIFFTAG_BITSPERSAMPLE, &bps);
    TIFFGetField(t, TIFFTAG_SAMPLEFORMAT, &fmt);
    TIFFGetField(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
    EXPECT_EQ(int(w), tex.width);
    EXPECT_EQ(int(h), tex.height);
    EXPECT_EQ(bps, 32);
    EXPECT_EQ(fmt, SAMPLEFORMAT_IEEEFP);
    EXPECT_EQ(spp, 1);
    std::vector<float> row(w);
    std::size_t finite = 0, mismatches = 0;
    for (std::uint32_t y = 0; y < h; ++y) {
      ASSERT_EQ(TIFFReadScanline(t, row.data(), y, 0), 1);
      for (std::uint32_t x = 0; x < w; ++x) {
        const float e = tex.atlas_k[std::size_t(y) * w + x];
        if (std::isfinite(e)) ++finite;
        if (std::isfinite(e) != std::isfinite(row[x]) || (std::isfinite(e) && e != row[x])) ++mismatches;
      }
    }
    TIFFClose(t);
    EXPECT_EQ(mismatches, 0u);
    EXPECT_GT(finite, std::size_t(w) * h / 10);
  }
}

// A map whose later keyframes drifted shows the wall twice; after the loop correction (corrected poses) the
// TSDF integrates every sweep at its corrected pose: one wall.
TEST(TsdfMesh, LoopCorrectedPosesGiveNoDoubledWall) {
  const simmap::SimMap m = simulateYaml("room", kRoom, 8.0);
  MapBuilder builder = builderOf(m);
  std::vector<std::pair<std::int64_t, SE3>> drifted, corrected;
  for (std::size_t k = 0; k < m.keyframes.size(); ++k) {
    const SE3& T = m.keyframes[k].T_world_cam;
    corrected.emplace_back(m.keyframes[k].id, T);
    if (k >= m.keyframes.size() / 2) drifted.emplace_back(m.keyframes[k].id, SE3(T.so3(), T.translation() + Vec3(0.25, 0.2, 0)));
  }
  builder.updatePoses(drifted);
  const meshq::Quality before = meshq::measure(m, buildMesh(builder, tsdfParams()), nullptr);
  builder.updatePoses(corrected);
  const meshq::Quality after = meshq::measure(m, buildMesh(builder, tsdfParams()), nullptr);
  print("room, half the keyframes drifted 32 cm", before);
  print("room, loop-corrected poses", after);
  EXPECT_GT(before.invented, 0.05);  // the drifted half's walls stand 20-25 cm off
  EXPECT_LE(after.invented, 0.01);
  EXPECT_LE(after.median_vertex_m, 0.02);
}

// The same through the map store, as a run and an export go: keyframes are written as they come (the later
// half drifted, before the loop closes), the loop correction rewrites their poses in the store (what
// MapStoreWriter::finish does with the corrected poses), and the mesh built from the reopened store - as
// `thermomap-cli export` builds it - has one wall: no vertex farther than 10 cm from the true surface beyond
// 1% of the area, where the uncorrected store's mesh stands a second wall 20-25 cm off.
TEST(TsdfMesh, StoreWithLoopCorrectedPosesExportsOneWall) {
  const simmap::SimMap m = simulateYaml("room", kRoom, 8.0);
  const fs::path dir = tempDir("loop_store");
  const std::string path = (dir / "map.tmdb").string();
  fs::remove(path);
  std::vector<std::pair<std::int64_t, SE3>> corrected;
  {
    MapStore store = MapStore::create(path);
    store.setCalibration(m.setup.calibration());
    for (std::size_t k = 0; k < m.keyframes.size(); ++k) {
      KeyframeData kf = m.keyframes[k];
      corrected.emplace_back(kf.id, kf.T_world_cam);
      if (k >= m.keyframes.size() / 2) kf.T_world_cam = SE3(kf.T_world_cam.so3(), kf.T_world_cam.translation() + Vec3(0.25, 0.2, 0));
      store.writeKeyframe(kf);
    }
  }
  auto meshOfStore = [&] {
    const MapStore store = MapStore::open(path);
    const MapBuilder b = mapBuilderFromStore(store);
    return meshq::measure(m, buildMesh(b, tsdfParams()), nullptr);
  };
  const meshq::Quality drifted = meshOfStore();
  MapStore::open(path, true).updateKeyframePoses(corrected);
  const meshq::Quality after = meshOfStore();
  print("store, half the keyframes drifted", drifted);
  print("store after the loop correction", after);
  EXPECT_GT(drifted.invented, 0.05);
  EXPECT_LE(after.invented, 0.01);
  EXPECT_LE(after.median_vertex_m, 0.02);
  EXPECT_GE(after.groups.at("wall").largest_piece, 0.90);  // one wall, in one piece
  std::error_code ec;
  fs::remove_all(dir, ec);
}

TEST(TsdfMesh, BadInputGetsAClearMessage) {
  const simmap::SimMap m = simulateYaml("facade", kFacade, 1.0);
  // Keyframes without their thermal images: the mesh is made, the atlas says what is missing.
  MapBuilder no_images(m.setup.calibration());
  for (auto kf : m.keyframes) {
    kf.frame = ThermalFrame();
    no_images.addKeyframe(std::move(kf));
  }
  const ThermoMesh mesh = buildMesh(no_images, tsdfParams());
  ASSERT_GT(mesh.triangleCount(), 10u);
  try {
    buildTextureAtlas(mesh, no_images);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has a thermal image"), std::string::npos) << e.what();
  }
  MeshParams zero = tsdfParams();
  zero.tsdf.voxel_m = 0;
  try {
    buildMesh(no_images, zero);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.tsdf_voxel_m"), std::string::npos) << e.what();
  }
}

