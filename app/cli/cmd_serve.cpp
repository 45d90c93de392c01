// thermomap-cli serve SESSION: streams a recorded or simulated session over the real protocols (a GigE
// Vision camera on 127.0.0.1 built on Aravis's fake camera, the LiDAR packets over UDP to 127.0.0.1:2368/8308
// with their recorded timing), so the live path can be tried without hardware.
#include <csignal>
#include <iostream>
#include <thread>

#include "commands.h"
#include "thermomap/sensors/session_server.h"

namespace thermomap::cli {
namespace {

std::atomic<int> g_serve_signal{0};
void onServeSignal(int s) { g_serve_signal = s; }

struct ServeArgs {
  std::string session;
  SessionServerOptions o;
  double loss_percent = 0;
  bool no_lidar = false;
  double linger_s = 1.0;
  std::string radiometric_features;  // "", "ax5", "irformat"
};

int runServe(ServeArgs& a) {
  a.o.gvsp_loss_ratio = a.loss_percent / 100.0;
  a.o.lidar = !a.no_lidar;
  if (a.radiometric_features == "ax5") a.o.camera_radiometry = SessionServerOptions::CameraRadiometry::Ax5;
  else if (a.radiometric_features == "irformat") a.o.camera_radiometry = SessionServerOptions::CameraRadiometry::IRFormat;
  SessionServer server(a.session, a.o);
  std::signal(SIGINT, onServeSignal);
  std::signal(SIGTERM, onServeSignal);
  std::cout << "serving " << a.session << ": camera " << server.cameraDeviceId() << " at " << server.cameraAddress()
            << " (" << server.width() << "x" << server.height() << (a.o.mono8_only ? " Mono8 only" : " Mono16")
            << (a.radiometric_features.empty() ? "" : ", FLIR " + a.radiometric_features + " radiometric features") << ", "
            << server.rateHz() << " Hz, " << server.frameCount() << " frames, GVSP loss " << a.loss_percent << " %)";
  if (a.o.lidar) std::cout << "; LiDAR to " << a.o.lidar_host << ":" << a.o.lidar_data_port << "/" << a.o.lidar_position_port;
  std::cout << "\nopen the camera by address (thermomap-cli record --camera " << server.cameraAddress()
            << " ...); the LiDAR starts with the first frame" << std::endl;
  while (!g_serve_signal && !server.finished()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (!g_serve_signal) std::this_thread::sleep_for(std::chrono::duration<double>(a.linger_s));
  const SessionServerStats s = server.stats();
  std::cout << "served " << s.frames_served << " frames and " << s.packets_sent << " LiDAR packets";
  if (!a.o.resend_relay_address.empty())
    std::cout << "; relay " << a.o.resend_relay_address << ": " << s.link_dropped << " GVSP packets dropped, "
              << s.resend_requests << " resend requests, " << s.packets_resent << " packets resent, "
              << s.resend_misses << " not in its cache";
  std::cout << std::endl;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  return kOk;
}

CommandRegistrar reg_serve(54, [](CLI::App& app) {
  auto a = std::make_shared<ServeArgs>();
  auto* cmd = app.add_subcommand("serve", "Stream a session over GigE Vision (fake camera on 127.0.0.1) and Velodyne UDP");
  cmd->add_option("session", a->session, "session folder")->required();
  cmd->add_option("--address", a->o.camera_address, "camera address (a local interface's, default 127.0.0.1)");
  cmd->add_option("--serial", a->o.camera_serial, "camera serial number (device id Aravis-Fake-SERIAL)");
  cmd->add_option("--loss", a->loss_percent, "GVSP packet loss in percent (Aravis's fake camera drops packets; with --resend-relay the relay does)");
  cmd->add_option("--resend-relay", a->o.resend_relay_address,
                  "serve the camera through a relay on this local address (e.g. 127.0.0.2) that applies --loss "
                  "and answers packet resends from its cache, as a real camera's resend buffer");
  cmd->add_flag("--mono8-only", a->o.mono8_only, "a camera offering only Mono8 (to see the refusal)");
  cmd->add_option("--radiometric-features", a->radiometric_features,
                  "the camera describes the session's radiometry with FLIR's GenICam features: ax5 (A35/A65: "
                  "TemperatureLinearMode/Resolution, R B F O) or irformat (A50/A70/A400/A700: IRFormat, R B F O)")
      ->check(CLI::IsMember({"ax5", "irformat"}));
  cmd->add_option("--lidar-host", a->o.lidar_host, "where the LiDAR packets go (default 127.0.0.1)");
  cmd->add_option("--lidar-port", a->o.lidar_data_port, "data packet port (default 2368)");
  cmd->add_option("--lidar-position-port", a->o.lidar_position_port, "position packet port (default 8308)");
  cmd->add_flag("--no-lidar", a->no_lidar, "camera only");
  cmd->add_option("--max-frames", a->o.max_frames, "serve only the first N frames");
  cmd->add_flag("--loop", a->o.loop, "start over at the end, stamps increasing (until Ctrl-C): long runs");
  cmd->add_option("--linger", a->linger_s, "seconds to stay on the network after the last frame (default 1)");
  cmd->callback([a]() { guarded("serve", [&] { return runServe(*a); }); });
});

}  // namespace
}  // namespace thermomap::cli
