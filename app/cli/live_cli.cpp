#include "live_cli.h"

#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <cstdio>
#include <iostream>

#include "thermomap/io/calibration.h"

namespace thermomap::cli {

namespace {
std::atomic<int> g_signal{0};
void onSignal(int s) { g_signal = s; }
}  // namespace

void addLiveDeviceOptions(CLI::App* cmd, LiveCliOptions& o) {
  cmd->add_option("--camera", o.camera, "GigE Vision camera: IPv4 address, device id or serial (thermomap-cli devices)")
      ->group("Live devices");
  cmd->add_option("--lidar", o.lidar, "Velodyne input: udp, udp:PORT, udp:ADDRESS:PORT, pcap:INTERFACE or pcap:INTERFACE:PORT (data port; default 2368)")->group("Live devices");
  cmd->add_option("--lidar-position-port", o.position_port, "UDP port of the position (GPS) packets (default 8308)")
      ->group("Live devices");
  cmd->add_option("--lidar-model", o.lidar_model, "LiDAR model written to the session (default VLP-16)")->group("Live devices");
  cmd->add_option("--calibration", o.calibration, "rig calibration.yaml (its camera size must be the camera's)")
      ->group("Live devices");
  cmd->add_option("--duration", o.duration_s, "stop after this many seconds (default: Ctrl-C)")->group("Live devices");
  cmd->add_option("--width", o.width, "camera Width to set")->group("Live devices");
  cmd->add_option("--height", o.height, "camera Height to set")->group("Live devices");
  cmd->add_option("--pixel-format", o.pixel_format, "Mono16 or Mono14 (default: Mono16 if offered)")->group("Live devices");
  cmd->add_option("--frame-rate", o.frame_rate, "camera AcquisitionFrameRate to set")->group("Live devices");
  cmd->add_option("--packet-size", o.packet_size, "GigE stream packet size (GevSCPSPacketSize) to set")->group("Live devices");
  cmd->add_flag("--no-reconnect", o.no_reconnect, "a lost camera stays lost")->group("Live devices");
  cmd->add_flag("--no-resend", o.no_resend, "no GigE packet resend requests")->group("Live devices");
  cmd->add_flag("--host-stamps", o.host_stamps,
                "stamp frames with the raw host receive time (default: the device time moved onto the host clock)")
      ->group("Live devices");
}

LiveSession::LiveSession(const LiveCliOptions& o) : o_(o) {
  if (o.camera.empty() && o.lidar.empty()) throw InputError("live input: give --camera and/or --lidar");
  if (o.calibration.empty()) throw InputError("live input: --calibration FILE is required (the rig calibration)");
  LiveSourceOptions lo;
  lo.calibration = loadCalibrationYaml(o.calibration);
  lo.use_camera = !o.camera.empty();
  lo.camera.device = o.camera;
  lo.camera.width = o.width;
  lo.camera.height = o.height;
  lo.camera.pixel_format = o.pixel_format;
  lo.camera.frame_rate_hz = o.frame_rate;
  lo.camera.packet_size = o.packet_size;
  lo.camera.reconnect = !o.no_reconnect;
  lo.camera.packet_resend = !o.no_resend;
  if (o.host_stamps) lo.camera.stamp_source = GigeCameraOptions::StampSource::HostReceive;
  if (!o.groundtruth.empty()) lo.groundtruth_device_clock = readTum(o.groundtruth);
  lo.use_lidar = !o.lidar.empty();
  if (lo.use_lidar) {
    lo.lidar = parseLidarSpec(o.lidar);
    lo.lidar.stream.position_port = o.position_port;
  }
  if (!o.record_dir.empty() && std::filesystem::exists(o.record_dir))
    throw InputError(o.record_dir + ": already exists; refusing to overwrite it (remove it or choose another folder)");
  source_ = std::make_unique<LiveSensorSource>(lo);
  if (!o.record_dir.empty()) {
    RecorderOptions ro;
    ro.out_dir = o.record_dir;
    ro.calibration = source_->calibration();
    ro.info.width = ro.calibration.camera.width;
    ro.info.height = ro.calibration.camera.height;
    ro.info.lidar_model = o.lidar_model;
    ro.info.created_by = "thermomap-cli record";
    ro.source_data_port = lo.lidar.stream.data_port;
    ro.source_position_port = lo.lidar.stream.position_port;
    if (const GigeCamera* cam = source_->camera()) {
      ro.info.thermal_model = cam->info().vendor + " " + cam->info().model;
      if (cam->frameRate() > 0) ro.info.thermal_rate_hz = cam->frameRate();
      ro.camera_description = cam->description();
    }
    if (const LiveLidarSource* l = source_->lidar()) {
      ro.lidar_description = l->description();
      ro.source_data_port = l->dataPort();
      ro.source_position_port = l->positionPort();
    }
    recorder_ = std::make_unique<SessionRecorder>(ro);
  }
  source_->start(recorder_.get());
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  t0_ = std::chrono::steady_clock::now();
  watcher_ = std::thread([this] { watch(); });
}

LiveSession::~LiveSession() {
  stop();
  if (watcher_.joinable()) watcher_.join();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

bool LiveSession::interrupted() const { return g_signal != 0; }

void LiveSession::stop() {
  stop_ = true;
  if (source_) source_->stop();
}

std::string LiveSession::statusLine() const {
  const LiveSourceStats s = source_->stats();
  char line[512];
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  int n = std::snprintf(line, sizeof line, "%6.1f s", t);
  if (source_->camera())
    n += std::snprintf(line + n, sizeof line - n, " | frames %llu (%.1f fps) incomplete %llu dropped %llu%s",
                       (unsigned long long)s.camera.completed, s.camera.fps, (unsigned long long)s.camera.incomplete,
                       (unsigned long long)(s.camera.dropped + s.frames_dropped), s.camera.connected ? "" : " LOST");
  if (source_->lidar())
    n += std::snprintf(line + n, sizeof line - n, " | packets %llu lost %llu bad %llu %.0f rpm",
                       (unsigned long long)s.lidar.data_packets, (unsigned long long)s.lidar.lost_packets,
                       (unsigned long long)s.lidar.malformed_packets, s.lidar.rpm);
  if (recorder_) {
    const RecorderStats r = recorder_->stats();
    n += std::snprintf(line + n, sizeof line - n, " | rec %.1f MB, drops %llu%s", double(r.bytes_written) / 1e6,
                       (unsigned long long)(r.frames_dropped + r.packets_dropped), r.failed ? " DISK ERROR" : "");
  }
  return line;
}

void LiveSession::watch() {
  const bool tty = !o_.quiet && !o_.json && ::isatty(2);
  auto last_print = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const auto& e : source_->takeEvents())
      if (!o_.json) std::cerr << (tty ? "\r\033[K" : "") << e << "\n";
    const auto now = std::chrono::steady_clock::now();
    if (g_signal) {
      if (!o_.json) std::cerr << (tty ? "\n" : "") << "stopping (signal " << g_signal << ")\n";
      source_->stop();
      break;
    }
    if (o_.duration_s > 0 && std::chrono::duration<double>(now - t0_).count() >= o_.duration_s) {
      source_->stop();
      break;
    }
    if (!o_.quiet && !o_.json && now - last_print >= std::chrono::seconds(1)) {
      last_print = now;
      std::cerr << (tty ? "\r\033[K" : "") << statusLine() << (tty ? "" : "\n") << std::flush;
    }
  }
  if (tty) std::cerr << "\n";
}

std::string LiveSession::finishRecording() {
  if (!recorder_) return "";
  source_->stopDevices();  // what arrived until now is queued; nothing arrives after it
  recorder_->finish();
  return o_.record_dir;
}

}  // namespace thermomap::cli
