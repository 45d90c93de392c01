// The recorder: a session v1 written on its own thread; drops when the disk falls behind are counted and
// listed; a killed recorder's DIR.partial is recovered; a full disk (a small tmpfs) loses nothing written.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>

#include "sensors_test_util.h"
#include "thermomap/io/session.h"
#include "thermomap/sensors/recorder.h"

using namespace thermomap;
using testutil::waitFor;

namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  static const bool cleanup = [] {
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("tm_rec_" + std::to_string(::getpid())), ec);
    });
    return true;
  }();
  (void)cleanup;
  const fs::path p = fs::temp_directory_path() / ("tm_rec_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

RecorderOptions options(const fs::path& out, int w = 64, int h = 48) {
  RecorderOptions o;
  o.out_dir = out.string();
  o.info.width = w, o.info.height = h;
  o.calibration.camera.width = w, o.calibration.camera.height = h;
  o.calibration.camera.fx = o.calibration.camera.fy = 50;
  o.calibration.camera.cx = w / 2.0, o.calibration.camera.cy = h / 2.0;
  return o;
}

ThermalFramePtr frame(std::uint64_t i, int w = 64, int h = 48) {
  auto f = std::make_shared<ThermalFrame>();
  f->width = w, f->height = h;
  f->index = i;
  f->stamp_ns = 1700000000000000000LL + std::int64_t(i) * 33333333;
  std::mt19937 rng{static_cast<unsigned>(i)};
  f->counts.resize(std::size_t(w) * h);
  for (auto& c : f->counts) c = std::uint16_t(rng());
  return f;
}

std::vector<std::uint8_t> packet(std::uint64_t i) {
  std::vector<std::uint8_t> p(1206, std::uint8_t(i));
  return p;
}

}  // namespace

TEST(Recorder, WritesASessionThatReopensBitExact) {
  const fs::path out = tempDir("rec");
  RecorderOptions o = options(out);
  o.source_data_port = 40111;  // packets arriving on a test port are written to the session's 2368
  SessionRecorder rec(o);
  EXPECT_TRUE(fs::exists(out.string() + ".partial/recording.yaml"));
  for (std::uint64_t i = 0; i < 30; ++i) {
    rec.addFrame(frame(i));
    const auto p = packet(i);
    rec.addLidarPacket(p.data(), p.size(), 1700000000000000000LL + std::int64_t(i) * 1000000, 40111);
  }
  rec.addEvent(1700000000500000000LL, "camera lost");
  rec.finish();
  const RecorderStats s = rec.stats();
  EXPECT_EQ(s.frames_written, 30u);
  EXPECT_EQ(s.packets_written, 30u);
  EXPECT_EQ(s.frames_dropped + s.packets_dropped, 0u);
  EXPECT_GT(s.bytes_written, 30u * 1206);
  SessionReader r(out.string());
  ASSERT_EQ(r.frames().size(), 30u);
  for (std::size_t i = 0; i < 30; ++i) EXPECT_EQ(r.readFrame(i).counts, frame(i)->counts);
  EXPECT_EQ(r.info().lidar_port, 2368);
  std::ifstream ev(out / "events.csv");
  std::string all((std::istreambuf_iterator<char>(ev)), {});
  EXPECT_NE(all.find("camera lost"), std::string::npos);
}

TEST(Recorder, DiskFallingBehindDropsAreCountedAndListed) {
  const fs::path out = tempDir("drops");
  RecorderOptions o = options(out, 320, 256);
  o.max_queued_frames = 2;
  SessionRecorder rec(o);
  const std::uint64_t n = 200;
  for (std::uint64_t i = 0; i < n; ++i) rec.addFrame(frame(i, 320, 256));  // far faster than PNG encoding
  rec.finish();
  const RecorderStats s = rec.stats();
  EXPECT_GT(s.frames_dropped, 0u);
  EXPECT_EQ(s.frames_written + s.frames_dropped, n);
  SessionReader r(out.string());
  EXPECT_EQ(r.frames().size(), s.frames_written);
  std::ifstream d(out / "drops.csv");
  std::string line;
  std::size_t listed = 0;
  while (std::getline(d, line)) listed += line.rfind("frame,", 0) == 0 && line.find("queue_full") != std::string::npos;
  EXPECT_EQ(listed, s.frames_dropped) << "every dropped frame is listed in drops.csv";
}

TEST(Recorder, KilledRecorderThenRecover) {
  const fs::path out = tempDir("killed");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    SessionRecorder rec(options(out));
    for (std::uint64_t i = 0;; ++i) {
      rec.addFrame(frame(i));
      const auto p = packet(i);
      rec.addLidarPacket(p.data(), p.size(), 1700000000000000000LL + std::int64_t(i) * 33333333 + 1000, 2368);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  const fs::path csv = out.string() + ".partial/thermal/frames.csv";
  auto rows = [&] {
    std::ifstream f(csv);
    return std::count(std::istreambuf_iterator<char>(f), {}, '\n');
  };
  ASSERT_TRUE(waitFor([&] { return rows() > 20; }, 20));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_FALSE(fs::exists(out)) << "a killed recording leaves only DIR.partial";
  EXPECT_THROW(SessionReader r(out.string()), InputError);
  const RecoverReport rep = recoverSession(out.string() + ".partial");
  EXPECT_EQ(rep.session_dir, out.string());
  EXPECT_GE(rep.frames, 20u);
  EXPECT_GE(rep.packets + 1, rep.frames);
  SessionReader r(out.string());
  ASSERT_EQ(r.frames().size(), rep.frames);
  for (std::size_t i = 0; i < r.frames().size(); ++i) ASSERT_EQ(r.readFrame(i).counts, frame(i)->counts) << i;
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  // Recover refuses what is not a recording.
  fs::create_directories(out.string() + "2.partial");
  try {
    recoverSession(out.string() + "2.partial");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("recording.yaml"), std::string::npos) << e.what();
  }
}

TEST(Recorder, FullDiskKeepsWhatWasWritten) {
  const fs::path mnt = tempDir("tmpfs");
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=600k") != 0) {
    // Not root: the same test again in a user and mount namespace of its own (unshare -rm), where this user is
    // root and may mount a tmpfs. Only when the kernel refuses those namespaces is there no small disk to fill.
    if (std::getenv("THERMOMAP_TEST_IN_USERNS")) GTEST_SKIP() << "cannot mount a small tmpfs, even in a user namespace";
    const std::string self = fs::read_symlink("/proc/self/exe").string();
    const std::string cmd = "unshare --user --map-root-user --mount env THERMOMAP_TEST_IN_USERNS=1 '" + self +
                            "' --gtest_filter=Recorder.FullDiskKeepsWhatWasWritten 2>&1";
    std::string out;
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
      char buf[4096];
      while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
      const int rc = ::pclose(p);
      if (out.find("[  SKIPPED ] 1 test") != std::string::npos || out.find("unshare failed") != std::string::npos)
        GTEST_SKIP() << "no small tmpfs: not root, and no user namespace for one:\n" << out;
      EXPECT_EQ(rc, 0) << out;
      EXPECT_NE(out.find("[  PASSED  ] 1 test"), std::string::npos) << out;
      return;
    }
    FAIL() << "cannot run " << cmd;
  }
  const fs::path out = mnt / "rec";
  RecorderStats s;
  {
    SessionRecorder rec(options(out, 320, 256));  // random 16-bit frames do not compress: ~165 KB each
    for (std::uint64_t i = 0; i < 12; ++i) {
      rec.addFrame(frame(i, 320, 256));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    waitFor([&] { return rec.stats().failed; }, 5);
    s = rec.stats();
    EXPECT_THROW(rec.finish(), InputError);
  }
  EXPECT_TRUE(s.failed);
  EXPECT_NE(s.error.find("rec.partial"), std::string::npos) << s.error;
  EXPECT_GT(s.frames_written, 0u);
  EXPECT_EQ(s.frames_written + s.frames_dropped, 12u);
  // Whatever reached the disk is there: copy it out and recover it.
  const fs::path copy = tempDir("fullcopy");
  fs::copy(out.string() + ".partial", copy.string() + ".partial", fs::copy_options::recursive);
  ::umount(mnt.c_str());
  const RecoverReport rep = recoverSession(copy.string() + ".partial");
  EXPECT_EQ(rep.frames, s.frames_written);
  SessionReader r(copy.string());
  for (std::size_t i = 0; i < r.frames().size(); ++i) EXPECT_EQ(r.readFrame(i).counts, frame(i, 320, 256)->counts);
}
