// The GigE Vision camera source against real GigE Vision cameras on 127.0.0.1: Aravis's ArvGvFakeCamera
// serving a simulated session (core/sensors SessionServer) and Aravis's own arv-fake-gv-camera-0.8 program.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <map>
#include <mutex>

#include "sensors_test_util.h"
#include "thermomap/engine/live_source.h"
#include "thermomap/io/session.h"
#include "thermomap/sensors/fake_gige_camera.h"
#include "thermomap/sensors/gige_camera.h"
#include "thermomap/sensors/session_server.h"

using namespace thermomap;
using testutil::smallSession;
using testutil::waitFor;

namespace {

struct Collector {
  std::mutex m;
  std::vector<ThermalFramePtr> frames;
  std::vector<std::int64_t> device_stamps;
  std::vector<std::pair<std::string, bool>> events;
  std::vector<std::chrono::steady_clock::time_point> event_times;
  GigeCamera::FrameCallback frameCb() {
    return [this](const ThermalFramePtr& f, std::int64_t dev) {
      std::lock_guard<std::mutex> lk(m);
      frames.push_back(f);
      device_stamps.push_back(dev);
    };
  }
  GigeCamera::EventCallback eventCb() {
    return [this](const std::string& e, bool ok) {
      std::lock_guard<std::mutex> lk(m);
      events.emplace_back(e, ok);
      event_times.push_back(std::chrono::steady_clock::now());
    };
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lk(m);
    return frames.size();
  }
  bool hasEvent(bool connected) {
    std::lock_guard<std::mutex> lk(m);
    for (const auto& e : events)
      if (e.second == connected) return true;
    return false;
  }
};

SessionServerOptions cameraOnly() {
  SessionServerOptions o;
  o.lidar = false;
  return o;
}

// The session's frames by stamp (the served device timestamp is the session stamp).
std::map<std::int64_t, std::size_t> framesByStamp(const SessionReader& r) {
  std::map<std::int64_t, std::size_t> m;
  for (std::size_t i = 0; i < r.frames().size(); ++i) m[r.frames()[i].stamp_ns] = i;
  return m;
}

}  // namespace

TEST(GigeCamera, OpenByAddressFramesArriveBitExact) {
  SessionReader reader(smallSession());
  SessionServer server(smallSession(), cameraOnly());
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  GigeCamera cam(o);
  EXPECT_EQ(cam.info().model, "Fake");
  EXPECT_EQ(cam.info().serial, "TM01");
  EXPECT_EQ(cam.info().address, "127.0.0.1");
  EXPECT_EQ(cam.width(), reader.info().width);
  EXPECT_EQ(cam.height(), reader.info().height);
  EXPECT_EQ(cam.pixelFormat(), "Mono16");
  Collector c;
  cam.start(c.frameCb(), c.eventCb());
  ASSERT_TRUE(waitFor([&] { return server.stats().camera_finished; }, 20));
  waitFor([&] { return c.count() >= reader.frames().size(); }, 2);
  cam.stop();
  ASSERT_EQ(c.frames.size(), reader.frames().size());
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    const ThermalFrame expect = reader.readFrame(i);
    ASSERT_EQ(c.frames[i]->counts, expect.counts) << "frame " << i;
    EXPECT_EQ(c.device_stamps[i], expect.stamp_ns) << "the device timestamp carries the session stamp";
    EXPECT_EQ(c.frames[i]->index, i);
    if (i) {
      EXPECT_GT(c.frames[i]->stamp_ns, c.frames[i - 1]->stamp_ns);
    }
  }
  const CameraStats s = cam.stats();
  EXPECT_EQ(s.completed, reader.frames().size());
  EXPECT_EQ(s.incomplete, 0u);
  EXPECT_EQ(s.dropped, 0u);
  // The device clock is the session's (the fake camera sends the session stamps): the offset is the host
  // clock's lead over it, which every frame's receive time shows (within the receive latency).
  const double lead_s = double(c.frames.back()->stamp_ns - c.device_stamps.back()) * 1e-9;
  EXPECT_NEAR(s.device_offset_s, lead_s, 0.5);
  EXPECT_NEAR(s.stamp_offset_s, lead_s, 1e-6) << "the frames' stamps are the device times moved by this offset";
  std::cout << "device clock offset " << s.device_offset_s << " s, drift estimate " << s.device_drift_ppm << " ppm\n";
}

TEST(GigeCamera, OpenByDeviceIdAndDiscovery) {
  SessionServerOptions so = cameraOnly();
  so.camera_serial = "TMID7";
  so.max_frames = 20;
  SessionServer server(smallSession(), so);
  bool listed = false;
  for (const auto& d : discoverCameras()) listed |= d.id == server.cameraDeviceId() && d.address == "127.0.0.1";
  EXPECT_TRUE(listed) << "discovery lists the fake camera on 127.0.0.1 as " << server.cameraDeviceId();
  GigeCameraOptions o;
  o.device = server.cameraDeviceId();  // "Aravis-Fake-TMID7"
  GigeCamera cam(o);
  EXPECT_EQ(cam.info().serial, "TMID7");
  EXPECT_EQ(cam.info().address, "127.0.0.1");
  Collector c;
  cam.start(c.frameCb());
  EXPECT_TRUE(waitFor([&] { return c.count() >= 5; }, 10));
}

TEST(GigeCamera, PacketLossCountedAndIncompleteFramesNeverDelivered) {
  SessionReader reader(smallSession());
  const auto by_stamp = framesByStamp(reader);
  SessionServerOptions so = cameraOnly();
  so.gvsp_loss_ratio = 0.01;  // 1 % of GVSP packets; a 320x256 frame is ~120 packets of 1400 bytes
  SessionServer server(smallSession(), so);
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  GigeCamera cam(o);
  Collector c;
  cam.start(c.frameCb());
  ASSERT_TRUE(waitFor([&] { return server.stats().camera_finished; }, 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  cam.stop();
  const CameraStats s = cam.stats();
  std::cout << "1 % GVSP loss: " << s.completed << " complete, " << s.incomplete << " incomplete, " << s.dropped
            << " dropped of " << server.stats().frames_served << " served; " << s.missing_packets
            << " packets missing, " << s.resent_packets << " resent\n";
  EXPECT_GT(s.incomplete, 0u);
  EXPECT_GT(s.missing_packets, 0u);
  EXPECT_EQ(s.completed + s.incomplete + s.dropped, server.stats().frames_served);
  // Every frame that reached the callback is exactly the served one: no corrupt image gets through.
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    const auto it = by_stamp.find(c.device_stamps[i]);
    ASSERT_NE(it, by_stamp.end());
    ASSERT_EQ(c.frames[i]->counts, reader.readFrame(it->second).counts);
  }
}

TEST(GigeCamera, KilledCameraNoticedThenReconnectsAndResumes) {
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  o.lost_after_s = 1.0;
  Collector c;
  std::unique_ptr<GigeCamera> cam;
  std::chrono::steady_clock::time_point killed;
  {
    SessionServer server(smallSession(), cameraOnly());
    cam = std::make_unique<GigeCamera>(o);
    cam->start(c.frameCb(), c.eventCb());
    ASSERT_TRUE(waitFor([&] { return c.count() >= 10; }, 10));
    killed = std::chrono::steady_clock::now();
  }  // the camera leaves the network mid-stream
  ASSERT_TRUE(waitFor([&] { return c.hasEvent(false); }, 5)) << "the lost camera is reported";
  double noticed_s;
  {
    std::lock_guard<std::mutex> lk(c.m);
    noticed_s = std::chrono::duration<double>(c.event_times.front() - killed).count();
    EXPECT_NE(c.events.front().first.find("127.0.0.1"), std::string::npos) << c.events.front().first;
    EXPECT_NE(c.events.front().first.find("lost"), std::string::npos) << c.events.front().first;
  }
  std::cout << "camera loss noticed after " << noticed_s << " s\n";
  EXPECT_FALSE(cam->stats().connected);
  const std::size_t before = c.count();
  const std::uint64_t last_index = c.frames.back()->index;
  SessionServer again(smallSession(), cameraOnly());
  ASSERT_TRUE(waitFor([&] { return c.hasEvent(true); }, 10)) << "reconnects when the camera is back";
  ASSERT_TRUE(waitFor([&] { return c.count() >= before + 10; }, 10)) << "and frames resume";
  EXPECT_GT(c.frames.back()->index, last_index + 1) << "the numbering leaves a gap at the loss";
  EXPECT_EQ(cam->stats().reconnects, 1u);
  EXPECT_EQ(cam->stats().lost_events, 1u);
  cam->stop();
}

// FLIR cameras describe their radiometry with GenICam features (Ax5: TemperatureLinearMode, a Boolean, and
// TemperatureLinearResolution; A50/A70/A400/A700: IRFormat; both: the Planck constants R, B, F, O). The
// camera's radiometry replaces the rig calibration's, with the calibration's emissivity and reflected
// temperature kept; a camera without such features leaves the calibration's.
TEST(GigeCamera, FlirRadiometricFeaturesOfTheServedSession) {
  const RigCalibration calib = SessionReader(smallSession()).calibration();
  ASSERT_EQ(calib.radiometry.mode, Radiometry::Mode::TemperatureLinear) << "the simulator's camera: TLinear 0.04 K";
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  {
    SessionServer server(smallSession(), cameraOnly());
    GigeCamera cam(o);
    EXPECT_FALSE(cam.radiometry().has_value()) << "Aravis's plain fake camera has no radiometric features";
    EXPECT_EQ(cam.description().find("radiometric"), std::string::npos) << cam.description();
  }
  using CR = SessionServerOptions::CameraRadiometry;
  {
    // `serve --radiometric-features ax5`: the session's TLinear 0.04 K as an Ax5 says it.
    SessionServerOptions so = cameraOnly();
    so.camera_radiometry = CR::Ax5;
    SessionServer server(smallSession(), so);
    GigeCamera cam(o);
    ASSERT_TRUE(cam.radiometry().has_value());
    EXPECT_EQ(cam.radiometry()->mode, Radiometry::Mode::TemperatureLinear);
    EXPECT_DOUBLE_EQ(cam.radiometry()->kelvin_per_count, calib.radiometry.kelvin_per_count);
    EXPECT_NE(cam.description().find("radiometric: temperature-linear 0.04 K"), std::string::npos) << cam.description();
  }
  {
    // IRFormat has no 0.04 K step: the rig says so instead of serving a wrong radiometry.
    SessionServerOptions so = cameraOnly();
    so.camera_radiometry = CR::IRFormat;
    try {
      SessionServer server(smallSession(), so);
      FAIL() << "0.04 K a count was served as IRFormat";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("0.01 or 0.1"), std::string::npos) << e.what();
    }
  }
}

// Raw output: the Planck constants (a camera's R is R1 / R2), in both FLIR feature styles.
TEST(GigeCamera, FlirPlanckFeaturesRead) {
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  using RF = FakeGigeCameraOptions::RadiometryFeatures;
  Radiometry planck;
  planck.mode = Radiometry::Mode::Planck;
  planck.planck = {14000.0, 1400.0, 1.0, -4000.0, 0.0125};
  for (const RF style : {RF::Ax5, RF::IRFormat}) {
    FakeGigeCameraOptions fo;
    fo.width = 64;
    fo.height = 48;
    fo.radiometry = planck;
    fo.radiometry_features = style;
    FakeGigeCamera fake(fo, [](std::vector<std::uint16_t>&, std::int64_t&) { return false; });
    GigeCamera cam(o);
    ASSERT_TRUE(cam.radiometry().has_value());
    const Radiometry r = *cam.radiometry();
    EXPECT_EQ(r.mode, Radiometry::Mode::Planck);
    const PlanckConstants& p = planck.planck;
    EXPECT_DOUBLE_EQ(r.planck.R1 / r.planck.R2, p.R1 / p.R2);
    EXPECT_DOUBLE_EQ(r.planck.B, p.B);
    EXPECT_DOUBLE_EQ(r.planck.F, p.F);
    EXPECT_DOUBLE_EQ(r.planck.O, p.O);
    for (const double counts : {6000.0, 9000.0, 15000.0})
      EXPECT_NEAR(r.countsToKelvin(counts), planck.countsToKelvin(counts), 1e-9) << counts;
    EXPECT_NE(cam.description().find("radiometric: Planck R 1.12e+06 B 1400 F 1 O -4000"), std::string::npos)
        << cam.description();
  }
}

// Temperature-linear output: Ax5 High 0.04 / Low 0.4 K a count, IRFormat 10 mK / 100 mK; the live source
// takes the camera's radiometry with the rig's emissivity and reflected temperature.
TEST(GigeCamera, FlirTemperatureLinearFeaturesReadAndTakenByTheLiveSource) {
  const RigCalibration calib = SessionReader(smallSession()).calibration();
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  using RF = FakeGigeCameraOptions::RadiometryFeatures;
  const std::vector<std::pair<RF, double>> linear = {{RF::Ax5, 0.04}, {RF::Ax5, 0.4}, {RF::IRFormat, 0.01}, {RF::IRFormat, 0.1}};
  for (const auto& [style, k] : linear) {
    FakeGigeCameraOptions fo;
    fo.width = 64;
    fo.height = 48;
    Radiometry lin;
    lin.mode = Radiometry::Mode::TemperatureLinear;
    lin.kelvin_per_count = k;
    fo.radiometry = lin;
    fo.radiometry_features = style;
    FakeGigeCamera fake(fo, [](std::vector<std::uint16_t>&, std::int64_t&) { return false; });
    {
      GigeCamera cam(o);  // one client at a time holds the camera's control channel
      ASSERT_TRUE(cam.radiometry().has_value()) << k;
      EXPECT_EQ(cam.radiometry()->mode, Radiometry::Mode::TemperatureLinear) << k;
      EXPECT_DOUBLE_EQ(cam.radiometry()->kelvin_per_count, k);
    }
    // The pipeline's live source takes the camera's radiometry and keeps the rig's object parameters.
    RigCalibration rig = calib;
    rig.camera.width = 64;
    rig.camera.height = 48;
    rig.radiometry.emissivity = 0.93;
    rig.radiometry.reflected_temp_k = 280.0;
    LiveSourceOptions lo;
    lo.use_lidar = false;
    lo.camera.device = "127.0.0.1";
    lo.calibration = rig;
    LiveSensorSource live(lo);
    EXPECT_EQ(live.calibration().radiometry.mode, Radiometry::Mode::TemperatureLinear);
    EXPECT_DOUBLE_EQ(live.calibration().radiometry.kelvin_per_count, k);
    EXPECT_DOUBLE_EQ(live.calibration().radiometry.emissivity, 0.93);
    EXPECT_DOUBLE_EQ(live.calibration().radiometry.reflected_temp_k, 280.0);
  }
}

// A radiometry the features cannot carry is refused with the reason.
TEST(GigeCamera, FakeCameraRefusesARadiometryItsFeaturesCannotCarry) {
  using RF = FakeGigeCameraOptions::RadiometryFeatures;
  FakeGigeCameraOptions bad;
  bad.radiometry = Radiometry{};  // temperature-linear 0.04 K a count
  bad.radiometry_features = RF::IRFormat;
  try {
    FakeGigeCamera fake(bad, [](std::vector<std::uint16_t>&, std::int64_t&) { return false; });
    FAIL() << "0.04 K a count was accepted for IRFormat";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0.01 or 0.1"), std::string::npos) << e.what();
  }
}

TEST(GigeCamera, Mono8OnlyCameraRefusedWithReason) {
  SessionServerOptions so = cameraOnly();
  so.mono8_only = true;
  auto server = std::make_unique<SessionServer>(smallSession(), so);
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  try {
    GigeCamera cam(o);
    FAIL() << "a Mono8-only camera was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("127.0.0.1"), std::string::npos) << m;
    EXPECT_NE(m.find("Mono8"), std::string::npos) << m;
    EXPECT_NE(m.find("Mono16"), std::string::npos) << m;
    EXPECT_NE(m.find("radiometry"), std::string::npos) << m;
  }
  // Asking for Mono8 explicitly is refused as well, on a camera that has Mono16.
  server.reset();
  server = std::make_unique<SessionServer>(smallSession(), cameraOnly());
  o.pixel_format = "Mono8";
  try {
    GigeCamera cam(o);
    FAIL() << "Mono8 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("refused"), std::string::npos) << e.what();
  }
}

TEST(GigeCamera, NonExistentDeviceNamed) {
  for (const std::string dev : {"127.0.0.77", "Nobody-Camera-0"}) {
    GigeCameraOptions o;
    o.device = dev;
    try {
      GigeCamera cam(o);
      FAIL() << dev << " opened";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(dev), std::string::npos) << m;
      EXPECT_NE(m.find("expected a GigE Vision camera"), std::string::npos) << m;
    }
  }
}

// A second, independent camera implementation: Aravis's arv-fake-gv-camera-0.8 program (aravis-tools).
TEST(GigeCamera, AravisFakeCameraProgram) {
  const char* tool = "/usr/bin/arv-fake-gv-camera-0.8";
  // aravis-tools is in packaging/debian-packages.txt: without it the install is broken, not the test optional.
  ASSERT_TRUE(std::filesystem::exists(tool)) << tool << " missing: install the Debian package aravis-tools "
                                             << "(packaging/install-deps.sh)";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(tool, tool, "-i", "127.0.0.1", "-s", "ARV9", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::unique_ptr<GigeCamera> cam;
  GigeCameraOptions o;
  o.device = "127.0.0.1";
  o.width = 256, o.height = 128;
  waitFor([&] {
    try {
      cam = std::make_unique<GigeCamera>(o);
      return true;
    } catch (const InputError&) {
      return false;
    }
  }, 5);
  ASSERT_TRUE(cam) << "arv-fake-gv-camera-0.8 did not answer on 127.0.0.1";
  EXPECT_EQ(cam->info().serial, "ARV9");
  EXPECT_EQ(cam->pixelFormat(), "Mono16") << "the camera starts in Mono8; the source switches it to Mono16";
  Collector c;
  cam->start(c.frameCb());
  EXPECT_TRUE(waitFor([&] { return c.count() >= 3; }, 10));
  cam->stop();
  kill(pid, SIGTERM);
  waitpid(pid, nullptr, 0);
  ASSERT_GE(c.frames.size(), 3u);
  EXPECT_EQ(c.frames[0]->width, 256);
  EXPECT_EQ(c.frames[0]->height, 128);
  // Its diagonal ramp: not a constant image.
  const auto& px = c.frames[0]->counts;
  EXPECT_NE(*std::min_element(px.begin(), px.end()), *std::max_element(px.begin(), px.end()));
}
