// KITTI folders as input: a simulator-written odometry folder reads back exactly as simulated (frames, clouds,
// poses, calibration) through KittiReader and SensorSource; a raw-layout drive made from it reads the same; bad
// folders get errors naming the missing file or field; the pipeline tracks the folder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/run_source.h"
#include "thermomap/engine/sensor_source.h"
#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/io/kitti.h"
#include "thermomap/sim/kitti_sim.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

sim::SimOptions options(double duration_s) {
  sim::SimOptions o;
  o.scene = "campus-loop";
  o.fast = true;
  o.duration_s = duration_s;
  o.seed = 3;
  o.format = "kitti";
  return o;
}

// One simulated folder shared by the tests (0.5 s: 5 frames), copied where a test damages it.
const fs::path& simulated() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "tm_kitti_sim";
    fs::remove_all(d);
    sim::writeKittiSession(options(0.5), d.string());
    return d;
  }();
  return dir;
}

fs::path copyOf(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tm_kitti_" + name);
  fs::remove_all(d);
  fs::copy(simulated(), d, fs::copy_options::recursive);
  return d;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

SE3 toSE3(const TumPose& p) { return SE3(SO3(Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz)), Vec3(p.tx, p.ty, p.tz)); }

std::string row(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(12);
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? " " : "") << v[i];
  return s.str();
}

}  // namespace

TEST(KittiSource, SimulatedFolderReadsBackAsSimulated) {
  sim::KittiSim truth(options(0.5));
  KittiReader r(simulated().string());  // the root: its one sequence is found
  EXPECT_EQ(r.layout(), KittiLayout::Odometry);
  EXPECT_EQ(r.camera(), "image_0");
  ASSERT_EQ(r.frames().size(), truth.frameCount());
  ASSERT_TRUE(r.hasGroundTruth());
  const RigCalibration tc = truth.calibration(), rc = r.calibration();
  EXPECT_EQ(rc.camera.width, tc.camera.width);
  EXPECT_EQ(rc.camera.height, tc.camera.height);
  EXPECT_NEAR(rc.camera.fx, tc.camera.fx, 1e-9);
  EXPECT_NEAR(rc.camera.cy, tc.camera.cy, 1e-9);
  EXPECT_FALSE(rc.radiometric);
  EXPECT_LT((rc.T_cam_lidar.matrix() - tc.T_cam_lidar.matrix()).norm(), 1e-9);
  const std::vector<TumPose> gt = r.groundTruth();
  SE3 T0_inv;
  for (std::size_t k = 0; k < truth.frameCount(); ++k) {
    const sim::KittiSimFrame f = truth.frame(k);
    const ThermalFrame img = r.readFrame(k);
    EXPECT_EQ(img.counts, f.image.counts) << "frame " << k;
    EXPECT_EQ(img.stamp_ns, std::llround(f.time_s * 1e9));
    const LidarScan scan = r.readScan(k);
    ASSERT_EQ(scan.points.size() * 4, f.cloud.size()) << "sweep " << k;
    EXPECT_GT(scan.points.size(), 50000u);  // HDL-64-like even at --fast
    int rings = 0;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      EXPECT_EQ(scan.points[i].x, f.cloud[4 * i]);
      EXPECT_EQ(scan.points[i].y, f.cloud[4 * i + 1]);
      EXPECT_EQ(scan.points[i].z, f.cloud[4 * i + 2]);
      EXPECT_EQ(scan.points[i].stamp_ns, scan.stamp_ns);  // no per-point time
      rings = std::max(rings, int(scan.points[i].ring) + 1);
    }
    EXPECT_EQ(rings, 64);
    // Ring 0 is the lowest beam: its points lie below the top ring's.
    double z0 = 0, z63 = 0;
    int n0 = 0, n63 = 0;
    for (const auto& p : scan.points) {
      const double el = std::atan2(p.z, std::hypot(p.x, p.y));
      if (p.ring == 0) z0 += el, ++n0;
      if (p.ring == 63) z63 += el, ++n63;
    }
    ASSERT_GT(n0, 0);
    ASSERT_GT(n63, 0);
    EXPECT_NEAR(z0 / n0 * 180 / M_PI, -24.33, 0.2);
    EXPECT_NEAR(z63 / n63 * 180 / M_PI, 2.0, 0.2);
    if (k == 0) T0_inv = f.T_world_cam.inverse();
    const SE3 want = T0_inv * f.T_world_cam, got = toSE3(gt[k]);
    EXPECT_LT((want.translation() - got.translation()).norm(), 1e-6) << "pose " << k;
    EXPECT_LT((want.so3().inverse() * got.so3()).log().norm(), 1e-6) << "pose " << k;
  }
}

TEST(KittiSource, SensorSourceStreamsSweepThenFrameFromTheSequenceFolder) {
  auto src = SensorSource::open((simulated() / "sequences" / "00").string());
  EXPECT_NE(src->description().find("KITTI odometry"), std::string::npos);
  EXPECT_EQ(src->frameCount(), 5u);
  bool deskew_note = false;
  for (const auto& n : src->notes()) deskew_note |= n.find("not deskewed") != std::string::npos;
  EXPECT_TRUE(deskew_note);
  SensorItem item;
  std::vector<char> kinds;
  std::int64_t last = -1;
  while (src->next(item)) {
    const std::int64_t t = item.frame ? item.frame->stamp_ns : item.scan->end_stamp_ns;
    EXPECT_GE(t, last);
    last = t;
    kinds.push_back(item.frame ? 'f' : 's');
  }
  EXPECT_EQ(std::string(kinds.begin(), kinds.end()), "sfsfsfsfsf");
}

TEST(KittiSource, RawDriveMadeFromTheSequenceReadsTheSame) {
  // A raw-layout date folder: calib files beside the drive, oxts from the true poses (IMU = velodyne).
  const fs::path seq = simulated() / "sequences" / "00";
  KittiReader odo(simulated().string());
  const fs::path date = fs::temp_directory_path() / "tm_kitti_raw" / "2011_09_26";
  fs::remove_all(date.parent_path());
  const fs::path drive = date / "2011_09_26_drive_0001_sync";
  for (const char* d : {"image_00/data", "velodyne_points/data", "oxts/data"}) fs::create_directories(drive / d);
  const RigCalibration& c = odo.calibration();
  {
    std::ofstream cc(date / "calib_cam_to_cam.txt");
    cc << "calib_time: 09-Jan-2012 13:57:47\nR_rect_00: 1 0 0 0 1 0 0 0 1\nP_rect_00: "
       << row({c.camera.fx, 0, c.camera.cx, 0, 0, c.camera.fy, c.camera.cy, 0, 0, 0, 1, 0}) << "\n";
    const Eigen::Matrix4d M = c.T_cam_lidar.matrix();
    std::ofstream vc(date / "calib_velo_to_cam.txt");
    vc << "calib_time: 15-Mar-2012 11:37:16\nR: "
       << row({M(0, 0), M(0, 1), M(0, 2), M(1, 0), M(1, 1), M(1, 2), M(2, 0), M(2, 1), M(2, 2)})
       << "\nT: " << row({M(0, 3), M(1, 3), M(2, 3)}) << "\n";
    std::ofstream iv(date / "calib_imu_to_velo.txt");
    iv << "R: 1 0 0 0 1 0 0 0 1\nT: 0 0 0\n";
  }
  std::ofstream ti(drive / "image_00" / "timestamps.txt"), tv(drive / "velodyne_points" / "timestamps.txt");
  const std::vector<TumPose> gt = odo.groundTruth();
  const double lat0 = 49.0, lon0 = 8.4, er = 6378137.0, scale = std::cos(lat0 * M_PI / 180);
  const double mx0 = scale * lon0 * M_PI * er / 180, my0 = scale * er * std::log(std::tan((90 + lat0) * M_PI / 360));
  for (std::size_t k = 0; k < odo.frames().size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%010zu", k);
    fs::copy_file(odo.frames()[k].image, drive / "image_00" / "data" / (std::string(name) + ".png"));
    fs::copy_file(odo.frames()[k].cloud, drive / "velodyne_points" / "data" / (std::string(name) + ".bin"));
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "2011-09-26 13:02:%02d.%09d", 25 + int(k / 10), int(k % 10) * 100000000);
    ti << stamp << "\n";
    tv << stamp << "\n";
    // T_w_imu = T_w_cam T_cam_imu with IMU = velodyne; world = a local tangent frame at (lat0, lon0).
    const SE3 T_w_velo = toSE3(gt[k]) * c.T_cam_lidar;
    const Vec3 p = T_w_velo.translation(), rpy = T_w_velo.so3().toRPY();
    const double lon = (mx0 + p.x()) * 180 / (scale * M_PI * er);
    const double lat = 360 / M_PI * std::atan(std::exp((my0 + p.y()) / (scale * er))) - 90;
    std::ofstream o(drive / "oxts" / "data" / (std::string(name) + ".txt"));
    o.precision(17);
    o << lat << " " << lon << " " << 100 + p.z() << " " << rpy.x() << " " << rpy.y() << " " << rpy.z();
    for (int i = 6; i < 30; ++i) o << " 0";
    o << "\n";
  }
  ti.close();
  tv.close();
  KittiReader raw(drive.string());
  EXPECT_EQ(raw.layout(), KittiLayout::Raw);
  EXPECT_EQ(raw.camera(), "image_00");
  ASSERT_EQ(raw.frames().size(), odo.frames().size());
  EXPECT_LT((raw.calibration().T_cam_lidar.matrix() - c.T_cam_lidar.matrix()).norm(), 1e-9);
  EXPECT_EQ(raw.calibration().camera.width, c.camera.width);
  EXPECT_EQ(raw.readFrame(3).counts, odo.readFrame(3).counts);
  EXPECT_EQ(raw.readScan(3).points.size(), odo.readScan(3).points.size());
  EXPECT_EQ(raw.frames()[1].stamp_ns - raw.frames()[0].stamp_ns, 100000000);
  ASSERT_TRUE(raw.hasGroundTruth());
  const std::vector<TumPose> rg = raw.groundTruth();
  // Relative to the first pose, the OXTS path is the simulated one (the Mercator scale is exact at lat0).
  const SE3 a0 = toSE3(rg[0]).inverse(), b0 = toSE3(gt[0]).inverse();
  for (std::size_t k = 0; k < rg.size(); ++k) {
    const SE3 a = a0 * toSE3(rg[k]), b = b0 * toSE3(gt[k]);
    EXPECT_LT((a.translation() - b.translation()).norm(), 2e-3) << k;
    EXPECT_LT((a.so3().inverse() * b.so3()).log().norm(), 1e-6) << k;
  }
  fs::remove_all(date.parent_path());
}

TEST(KittiSource, NoCalibTxtNamesTheFile) {
  const fs::path d = copyOf("nocalib");
  fs::remove(d / "sequences" / "00" / "calib.txt");
  const std::string e = errorOf([&] { SensorSource::open(d.string()); });
  EXPECT_NE(e.find((d / "sequences" / "00" / "calib.txt").string() + ": missing"), std::string::npos) << e;
  EXPECT_NE(e.find("Tr"), std::string::npos) << e;
  fs::remove_all(d);
}

TEST(KittiSource, CalibWithoutTrNamesTheKey) {
  const fs::path d = copyOf("notr");
  const fs::path calib = d / "sequences" / "00" / "calib.txt";
  std::ifstream in(calib);
  std::string text, line;
  while (std::getline(in, line))
    if (line.rfind("Tr:", 0) != 0) text += line + "\n";
  in.close();
  std::ofstream(calib) << text;
  const std::string e = errorOf([&] { KittiReader r(d.string()); });
  EXPECT_NE(e.find("calib.txt: no 'Tr:' line"), std::string::npos) << e;
  fs::remove_all(d);
}

TEST(KittiSource, FrameCountsThatDifferAreNamed) {
  {
    const fs::path d = copyOf("fewclouds");
    fs::remove(d / "sequences" / "00" / "velodyne" / "000004.bin");
    const std::string e = errorOf([&] { KittiReader r(d.string()); });
    EXPECT_NE(e.find("frame counts differ"), std::string::npos) << e;
    EXPECT_NE(e.find("image_0 has 5"), std::string::npos) << e;
    EXPECT_NE(e.find("velodyne has 4"), std::string::npos) << e;
    fs::remove_all(d);
  }
  {
    const fs::path d = copyOf("moretimes");
    std::ofstream(d / "sequences" / "00" / "times.txt", std::ios::app) << "5.000000e-01\n";
    const std::string e = errorOf([&] { KittiReader r(d.string()); });
    EXPECT_NE(e.find("times.txt (lines) has 6"), std::string::npos) << e;
    fs::remove_all(d);
  }
  {
    const fs::path d = copyOf("fewposes");
    std::ofstream(d / "poses" / "00.txt", std::ios::trunc) << "1 0 0 0 0 1 0 0 0 0 1 0\n";
    const std::string e = errorOf([&] { KittiReader r(d.string()); });
    EXPECT_NE(e.find("00.txt (poses) has 1"), std::string::npos) << e;
    fs::remove_all(d);
  }
}

TEST(KittiSource, TruncatedBinNamesTheFileAndOffset) {
  const fs::path d = copyOf("truncated");
  const fs::path bin = d / "sequences" / "00" / "velodyne" / "000002.bin";
  const auto size = fs::file_size(bin);
  fs::resize_file(bin, size - 7);
  // The folder opens (sizes are read lazily); the sweep's read names the file and the offset.
  auto src = SensorSource::open(d.string());
  SensorItem item;
  const std::string e = errorOf([&] {
    while (src->next(item)) {
    }
  });
  EXPECT_NE(e.find(bin.string()), std::string::npos) << e;
  EXPECT_NE(e.find("not a multiple of 16"), std::string::npos) << e;
  EXPECT_NE(e.find("byte offset " + std::to_string((size - 7) / 16 * 16)), std::string::npos) << e;
  fs::remove_all(d);
}

TEST(KittiSource, PipelineTracksTheSimulatedFolder) {
  const fs::path d = fs::temp_directory_path() / "tm_kitti_track";
  fs::remove_all(d);
  sim::writeKittiSession(options(3.0), d.string());
  auto src = SensorSource::open(d.string());
  Pipeline p(src->calibration(), PipelineParams{});
  runToEnd(*src, p);
  const PipelineSummary& s = p.summary();
  EXPECT_EQ(s.frames, 30u);
  EXPECT_EQ(s.lost_frames, 0u);
  EXPECT_EQ(s.frames_without_lidar, 0u);  // every 60 k+ point sweep used, none dropped
  PoseTrajectory gt, est;
  for (const auto& g : src->groundTruth()) gt.push_back({g.stamp_s, toSE3(g)});
  for (const auto& t : s.trajectory) est.push_back({double(t.stamp_ns) * 1e-9, t.T_world_cam});
  EvalOptions eo;
  eo.max_dt_s = 0.005;
  const EvalResult e = evaluateTrajectory(gt, est, eo);
  EXPECT_GT(e.path_length_m, 10.0);
  EXPECT_LT(e.ape_percent(), 1.0);  // odometry on a 3 s vehicle drive; the full figures are in docs/tracking-kitti.md
  fs::remove_all(d);
}

TEST(KittiSource, SweepsOfOverHundredThousandPointsAreSubsampledNotDropped) {
  // Full resolution (1226x370, 2250 firings a turn), 1 s: every sweep has over 100 k points.
  sim::SimOptions o = options(1.0);
  o.fast = false;
  const fs::path d = fs::temp_directory_path() / "tm_kitti_full";
  fs::remove_all(d);
  sim::writeKittiSession(o, d.string());
  auto src = SensorSource::open(d.string());
  EXPECT_EQ(src->calibration().camera.width, 1226);
  EXPECT_EQ(src->calibration().camera.height, 370);
  PipelineParams params;
  Pipeline p(src->calibration(), params);
  SensorItem item;
  std::size_t scans = 0;
  while (src->next(item)) {
    if (item.frame) {
      p.pushFrame(item.frame);
    } else {
      EXPECT_GT(item.scan->points.size(), 100000u);
      ++scans;
      p.pushScan(item.scan);
    }
  }
  p.finish();
  const PipelineSummary& s = p.summary();
  EXPECT_EQ(scans, 10u);
  EXPECT_EQ(s.frames_without_lidar, 0u);
  EXPECT_EQ(s.lost_frames, 0u);
  ASSERT_FALSE(s.keyframes_list.empty());
  for (const auto& kf : s.keyframes_list) {
    EXPECT_TRUE(kf->depth_from_lidar);
    EXPECT_GT(kf->points.size(), 50u);
    EXPECT_LE(kf->points.size(), std::size_t(params.tracker.depth.max_points));  // the depth sampler's budget
    ASSERT_TRUE(kf->sweep);
    EXPECT_GT(kf->sweep->size(), 100000u);  // the whole sweep kept for mapping
  }
  fs::remove_all(d);
}
