// Packet resend end to end: Aravis's fake GigE camera (127.0.0.1) behind the test rig's GvspResendRelay
// (127.0.0.2), which drops 1 % of the GVSP packets like a lossy link and answers GVCP PACKETRESEND_CMD from its
// cache like a real camera's resend buffer (the fake camera has none). The client is the real Aravis stream
// (GigeCamera). With resends answered at least 99 % of the frames arrive complete; without, most do not;
// in both cases every delivered frame is bit-exact (an incomplete frame never reaches the consumer).
#include <gtest/gtest.h>

#include <map>
#include <mutex>

#include "sensors_test_util.h"
#include "thermomap/io/session.h"
#include "thermomap/sensors/gige_camera.h"
#include "thermomap/sensors/resend_relay.h"
#include "thermomap/sensors/session_server.h"

using namespace thermomap;
using testutil::smallSession;
using testutil::waitFor;

namespace {
constexpr std::uint64_t kFrames = 200;  // 6.7 s at 30 Hz: the 2 s session served in a loop

struct Received {
  std::mutex m;
  std::vector<ThermalFramePtr> frames;
  std::vector<std::int64_t> device_stamps;
};

struct Outcome {
  CameraStats camera;
  std::uint64_t served = 0;
};

// Streams kFrames through the relay at `relay_address` into a GigeCamera; checks every delivered frame against
// the session (the served device stamp names the frame; a looped pass adds the session's span to it).
Outcome stream(const std::string& relay_address, SessionServer& server, int packet_size = 0) {
  SessionReader reader(smallSession());
  std::map<std::int64_t, std::size_t> by_stamp;
  for (std::size_t i = 0; i < reader.frames().size(); ++i) by_stamp[reader.frames()[i].stamp_ns] = i;
  const auto& fr = reader.frames();
  const std::int64_t span = fr.back().stamp_ns - fr.front().stamp_ns + (fr[1].stamp_ns - fr[0].stamp_ns);
  GigeCameraOptions o;
  o.device = relay_address;
  o.packet_size = packet_size;  // 0: the camera's 1400 bytes (118 packets a 320x256 frame); 8000: 21 packets
  GigeCamera cam(o);
  Received r;
  cam.start([&](const ThermalFramePtr& f, std::int64_t dev) {
    std::lock_guard<std::mutex> lk(r.m);
    r.frames.push_back(f);
    r.device_stamps.push_back(dev);
  });
  EXPECT_TRUE(waitFor([&] { return server.stats().frames_served >= kFrames; }, 60));
  // The frames served up to now are the ones the client must account for; the server goes on serving (it loops)
  // while the last of them are resent and while the client stops, and those later frames may never reach it.
  Outcome out;
  out.served = server.stats().frames_served;
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // the last frames' resends
  cam.stop();
  out.camera = cam.stats();
  std::lock_guard<std::mutex> lk(r.m);
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    std::int64_t t = r.device_stamps[i];
    while (t > fr.back().stamp_ns) t -= span;
    const auto it = by_stamp.find(t);
    EXPECT_NE(it, by_stamp.end()) << "frame " << i << " has no served stamp";
    if (it == by_stamp.end()) continue;
    EXPECT_EQ(r.frames[i]->counts, reader.readFrame(it->second).counts) << "delivered frame " << i << " is corrupt";
  }
  return out;
}

SessionServerOptions served(double loss) {
  SessionServerOptions so;
  so.lidar = false;
  so.loop = true;
  so.gvsp_loss_ratio = loss;
  return so;
}
}  // namespace

// The fraction of the frames the client accounted for that arrived complete. Every frame served before the
// 400 ms grace is accounted for (complete, incomplete, dropped or late), but for the last one or two, which may
// still be on their way.
double completeFraction(const Outcome& o) {
  const std::uint64_t seen = o.camera.completed + o.camera.incomplete + o.camera.dropped + o.camera.late;
  EXPECT_GE(seen + 2, o.served);
  return seen ? double(o.camera.completed) / double(seen) : 0.0;
}

void report(const char* what, const Outcome& o, const SessionServerStats& s) {
  std::cout << what << ": " << o.camera.completed << " complete (" << o.served << " served before the grace; "
            << 100.0 * completeFraction(o) << " % of the frames accounted for), " << o.camera.incomplete << " incomplete, "
            << o.camera.dropped << " dropped, " << o.camera.late << " late; link dropped " << s.link_dropped
            << " packets, " << s.resend_requests << " resend requests, " << s.packets_resent << " packets resent, "
            << s.resend_misses << " not cached; Aravis: " << o.camera.resent_packets << " resent, "
            << o.camera.missing_packets << " missing\n";
}

// The target: at 1 % GVSP loss resends recover >= 99 % of the frames (8000-byte packets: the relay, a user-space
// process on the same loaded cores as everything else, then forwards 630 packets a second instead of 3500).
TEST(ResendRelay, OnePercentLossRecoveredByResends) {
  SessionServerOptions so = served(0.01);
  so.resend_relay_address = "127.0.0.2";  // clients open the camera through the relay
  SessionServer server(smallSession(), so);
  ASSERT_EQ(server.cameraAddress(), "127.0.0.2");
  const Outcome o = stream("127.0.0.2", server, 8000);
  const SessionServerStats s = server.stats();
  report("1 % GVSP loss with resends, 8000 B packets", o, s);
  EXPECT_GT(s.link_dropped, 0u) << "the link dropped packets";
  EXPECT_GT(s.packets_resent, 0u) << "the client asked for them and got them";
  EXPECT_GE(completeFraction(o), 0.99);
}

// The camera's default 1400-byte packets (118 a frame): resends still recover nearly every frame; how close to
// 99 % depends on the machine's load (docs/live-sensors.md), so the bound here is 95 %.
TEST(ResendRelay, DefaultPacketSizeMostlyRecovered) {
  SessionServerOptions so = served(0.01);
  so.resend_relay_address = "127.0.0.2";
  SessionServer server(smallSession(), so);
  const Outcome o = stream("127.0.0.2", server);
  const SessionServerStats s = server.stats();
  report("1 % GVSP loss with resends, 1400 B packets", o, s);
  EXPECT_GT(s.packets_resent, 0u);
  EXPECT_GE(completeFraction(o), 0.95);
}

TEST(ResendRelay, WithoutResendAnswersLossLeavesFramesIncomplete) {
  SessionServer server(smallSession(), served(0.0));
  ResendRelayOptions ro;
  ro.relay_address = "127.0.0.2";
  ro.loss_ratio = 0.01;
  ro.answer_resends = false;  // a camera without a resend buffer (Aravis's fake camera itself)
  GvspResendRelay relay(ro);
  const Outcome o = stream("127.0.0.2", server);
  const double complete = double(o.camera.completed) / double(o.served);
  std::cout << "1 % GVSP loss, no resends answered: " << o.camera.completed << " complete of " << o.served << " ("
            << 100.0 * complete << " %), " << o.camera.incomplete << " incomplete\n";
  EXPECT_GT(o.camera.incomplete, 0u);
  EXPECT_LT(complete, 0.9) << "~120 packets a frame at 1 % loss: 0.99^120 = 30 % complete without resends";
}

TEST(ResendRelay, BadRelayAddressNamed) {
  ResendRelayOptions ro;
  ro.relay_address = "192.0.2.77";  // TEST-NET-1: no local interface has it
  try {
    GvspResendRelay relay(ro);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("192.0.2.77"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected a local address"), std::string::npos) << e.what();
  }
}
