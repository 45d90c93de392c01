// Pinhole + radial-tangential camera: distortion inverse, projection round trips, analytic Jacobians
// against central differences, undistortion maps, pyramid-level intrinsics.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/image.h"

using namespace thermomap;

namespace {

// A 640x512 thermal camera with a ~48 degree lens and the strong barrel distortion typical of
// small germanium lenses.
PinholeRadTan thermalCamera() {
  PinholeRadTan c;
  c.width = 640;
  c.height = 512;
  c.fx = 720.0;
  c.fy = 716.0;
  c.cx = 322.3;
  c.cy = 254.1;
  c.k1 = -0.38;
  c.k2 = 0.18;
  c.p1 = 1.2e-3;
  c.p2 = -7e-4;
  c.k3 = -0.04;
  return c;
}

// Pincushion with strong tangential terms (a decentred lens).
PinholeRadTan pincushionCamera() {
  PinholeRadTan c = thermalCamera();
  c.k1 = 0.12;
  c.k2 = 0.05;
  c.k3 = 0.0;
  c.p1 = -4e-3;
  c.p2 = 3e-3;
  return c;
}

}  // namespace

TEST(Camera, UndistortInvertsPincushionAndTangential) {
  const PinholeRadTan cam = pincushionCamera();
  double worst = 0;
  for (int v = 0; v < cam.height; v += 9) {
    for (int u = 0; u < cam.width; u += 9) {
      const Eigen::Vector2d xd((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy);
      worst = std::max(worst, (cam.distort(cam.undistort(xd)) - xd).norm());
    }
  }
  EXPECT_LT(worst, 1e-10);
  const Eigen::Vector3d p(-1.1, 0.9, 2.5);
  EXPECT_LT((cam.unproject(*cam.project(p)) * p.z() - p).norm(), 1e-9);
}

TEST(Camera, UndistortInvertsDistortOverTheImage) {
  const PinholeRadTan cam = thermalCamera();
  double worst = 0;
  for (int v = 0; v < cam.height; v += 7) {
    for (int u = 0; u < cam.width; u += 7) {
      const Eigen::Vector2d xd((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy);
      const Eigen::Vector2d xn = cam.undistort(xd);
      worst = std::max(worst, (cam.distort(xn) - xd).norm());
      // Barrel distortion: the undistorted point lies further out than the distorted one.
      if (xd.norm() > 0.1) {
        EXPECT_GT(xn.norm(), xd.norm());
      }
    }
  }
  EXPECT_LT(worst, 1e-10);
  // The corner pixel (the farthest, hardest point) in the other direction too.
  const Eigen::Vector2d xn(-0.62, -0.51);
  EXPECT_LT((cam.undistort(cam.distort(xn)) - xn).norm(), 1e-10);
}

TEST(Camera, DistortJacobianMatchesNumeric) {
  const PinholeRadTan cam = thermalCamera();
  const double h = 1e-7;
  for (const Eigen::Vector2d& xn : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(-0.5, 0.4)}) {
    Eigen::Matrix2d num;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d d = Eigen::Vector2d::Unit(i) * h;
      num.col(i) = (cam.distort(xn + d) - cam.distort(xn - d)) / (2 * h);
    }
    EXPECT_LT((cam.distortJacobian(xn) - num).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(Camera, ProjectUnprojectRoundTrip) {
  const PinholeRadTan cam = thermalCamera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uu(0, cam.width - 1), uv(0, cam.height - 1), uz(0.3, 80.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d px(uu(rng), uv(rng));
    const double z = uz(rng);
    const Eigen::Vector3d ray = cam.unproject(px);
    EXPECT_DOUBLE_EQ(ray.z(), 1.0);
    const auto back = cam.project(ray * z);
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((*back - px).norm(), 1e-7);
  }
  // And from the 3D side.
  const Eigen::Vector3d p(1.2, -0.8, 4.0);
  const auto uvp = cam.project(p);
  ASSERT_TRUE(uvp.has_value());
  EXPECT_LT((cam.unproject(*uvp) * p.z() - p).norm(), 1e-9);
}

TEST(Camera, ProjectRejectsPointsBehindOrAtTheCamera) {
  const PinholeRadTan cam = thermalCamera();
  EXPECT_FALSE(cam.project(Eigen::Vector3d(0, 0, 0)).has_value());
  EXPECT_FALSE(cam.project(Eigen::Vector3d(1, 1, -2)).has_value());
  EXPECT_FALSE(cam.project(Eigen::Vector3d(1, 1, 0.05), 0.1).has_value());
  EXPECT_TRUE(cam.project(Eigen::Vector3d(1, 1, 0.2), 0.1).has_value());
  // The principal point projects to itself.
  const auto c = cam.project(Eigen::Vector3d(0, 0, 3));
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->x(), cam.cx, 1e-12);
  EXPECT_NEAR(c->y(), cam.cy, 1e-12);
}

TEST(Camera, ProjectJacobianMatchesNumeric) {
  for (const PinholeRadTan& cam : {thermalCamera(), pincushionCamera(), thermalCamera().undistorted()}) {
    const double h = 1e-6;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.1, 0.2, 2.0), Eigen::Vector3d(-1.5, 1.0, 3.0),
                                    Eigen::Vector3d(2.0, -1.4, 4.0), Eigen::Vector3d(0, 0, 0.5)}) {
      Eigen::Matrix<double, 2, 3> num;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d d = Eigen::Vector3d::Unit(i) * h;
        num.col(i) = (*cam.project(p + d) - *cam.project(p - d)) / (2 * h);
      }
      const Eigen::Matrix<double, 2, 3> J = cam.projectJacobian(p);
      EXPECT_LT((J - num).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, num.cwiseAbs().maxCoeff()))
          << p.transpose() << "\n" << J << "\n" << num;
    }
  }
}

TEST(Camera, UndistortMapsAgreeWithDistort) {
  const PinholeRadTan cam = thermalCamera();
  std::vector<float> mx, my;
  cam.undistortMaps(mx, my);
  ASSERT_EQ(mx.size(), std::size_t(cam.width) * cam.height);
  ASSERT_EQ(my.size(), mx.size());
  const PinholeRadTan ideal = cam.undistorted();
  double worst = 0;
  for (int v = 0; v < cam.height; v += 5) {
    for (int u = 0; u < cam.width; u += 5) {
      const std::size_t i = std::size_t(v) * cam.width + u;
      // The ray of ideal pixel (u, v) seen through the real lens lands where the map says...
      const Eigen::Vector3d ray = ideal.unproject(Eigen::Vector2d(u, v));
      const Eigen::Vector2d real = *cam.project(ray);
      worst = std::max(worst, (real - Eigen::Vector2d(mx[i], my[i])).norm());
      // ...and unprojecting that distorted pixel gives back the same ray.
      const Eigen::Vector3d back = cam.unproject(Eigen::Vector2d(mx[i], my[i]));
      EXPECT_LT((back - ray).norm(), 1e-5);
    }
  }
  EXPECT_LT(worst, 1e-3);  // float storage of a coordinate up to ~700 px
  // Barrel distortion: ideal corners map inside... the distorted image is pulled toward the centre.
  EXPECT_GT(mx[0], 0.0f);
  EXPECT_GT(my[0], 0.0f);
  // Without distortion the maps are the identity.
  ideal.undistortMaps(mx, my);
  EXPECT_FLOAT_EQ(mx[std::size_t(100) * cam.width + 37], 37.0f);
  EXPECT_FLOAT_EQ(my[std::size_t(100) * cam.width + 37], 100.0f);
}

TEST(Camera, AtLevelMatchesTwoByTwoMeanPyramid) {
  PinholeRadTan cam = thermalCamera().undistorted();
  const PinholeRadTan l1 = cam.atLevel(1);
  EXPECT_DOUBLE_EQ(l1.fx, cam.fx / 2);
  EXPECT_DOUBLE_EQ(l1.fy, cam.fy / 2);
  EXPECT_DOUBLE_EQ(l1.cx, (cam.cx + 0.5) / 2 - 0.5);
  EXPECT_DOUBLE_EQ(l1.cy, (cam.cy + 0.5) / 2 - 0.5);
  EXPECT_EQ(l1.width, 320);
  EXPECT_EQ(l1.height, 256);
  const PinholeRadTan l3 = cam.atLevel(3);
  EXPECT_EQ(l3.width, 80);
  EXPECT_EQ(l3.height, 64);
  EXPECT_DOUBLE_EQ(l3.fx, cam.fx / 8);
  EXPECT_DOUBLE_EQ(cam.atLevel(0).cx, cam.cx);

  // A linear intensity ramp survives the 2x2 mean exactly, so a 3D point must read the same
  // intensity at every level when projected with that level's intrinsics.
  ImageF img(cam.width, cam.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) img.at(x, y) = 0.25f * x - 0.5f * y + 300.f;
  const Pyramid pyr = Pyramid::build(img, 4, false);
  const Eigen::Vector3d p(0.7, -0.3, 5.0);
  const Eigen::Vector2d uv0 = *cam.project(p);
  const float ref = img.bilinear(float(uv0.x()), float(uv0.y()));
  for (int l = 1; l < 4; ++l) {
    const Eigen::Vector2d uvl = *cam.atLevel(l).project(p);
    EXPECT_NEAR(pyr.levels[l].bilinear(float(uvl.x()), float(uvl.y())), ref, 2e-3) << "level " << l;
  }
}
