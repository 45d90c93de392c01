// thermomap-cli record --camera ID|ADDRESS --lidar udp[:ADDR:PORT]|pcap:IFACE --calibration FILE --out DIR
// [--duration S]: records a session v1 from live devices with a status line; and
// thermomap-cli recover DIR.partial: turns a killed recording into a valid session.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "live_cli.h"

namespace thermomap::cli {
namespace {

int runRecord(LiveCliOptions o) {
  if (o.record_dir.empty()) {
    std::cerr << "thermomap-cli record: --out DIR is required\n";
    return kUsage;
  }
  LiveSession live(o);
  if (!o.quiet && !o.json) std::cerr << "recording " << live.source().description() << " into " << o.record_dir << ".partial\n";
  SensorItem item;
  while (live.source().next(item)) {
  }
  const LiveSourceStats s = live.source().stats();
  live.stop();
  const std::string dir = live.finishRecording();
  const RecorderStats r = live.recorder()->stats();
  nlohmann::ordered_json rep;
  rep["session"] = dir;
  rep["frames_received"] = r.frames_received;
  rep["frames_written"] = r.frames_written;
  rep["frames_dropped"] = r.frames_dropped;
  rep["packets_received"] = r.packets_received;
  rep["packets_written"] = r.packets_written;
  rep["packets_dropped"] = r.packets_dropped;
  rep["bytes_written"] = r.bytes_written;
  rep["camera_completed"] = s.camera.completed;
  rep["camera_incomplete"] = s.camera.incomplete;
  rep["camera_dropped"] = s.camera.dropped;
  rep["camera_late"] = s.camera.late;
  rep["camera_resent_packets"] = s.camera.resent_packets;
  rep["camera_missing_packets"] = s.camera.missing_packets;
  rep["camera_lost_events"] = s.camera.lost_events;
  rep["camera_reconnects"] = s.camera.reconnects;
  rep["device_clock_offset_s"] = s.camera.device_offset_s;
  rep["device_clock_drift_ppm"] = s.camera.device_drift_ppm;
  rep["lidar_packets"] = s.lidar.data_packets;
  rep["lidar_lost_packets"] = s.lidar.lost_packets;
  rep["lidar_malformed_packets"] = s.lidar.malformed_packets;
  rep["lidar_rpm"] = s.lidar.rpm;
  rep["writer_cpu_s"] = r.write_cpu_s;
  rep["writer_nice"] = r.writer_nice;
  std::vector<double> lat = s.latency_ms;
  std::sort(lat.begin(), lat.end());
  auto q = [&](double f) { return lat.empty() ? 0.0 : lat[std::size_t(f * double(lat.size() - 1))]; };
  rep["delivery_latency_ms_median"] = q(0.5);  // complete frame arrived -> handed to the consumer
  rep["delivery_latency_ms_p99"] = q(0.99);
  rep["delivery_latency_ms_max"] = lat.empty() ? 0.0 : lat.back();
  if (o.json) std::cout << rep.dump(2) << "\n";
  else if (!o.quiet)
    std::cout << "wrote " << dir << ": " << r.frames_written << " frames (" << r.frames_dropped << " dropped), "
              << r.packets_written << " LiDAR packets (" << r.packets_dropped << " dropped), "
              << double(r.bytes_written) / 1e6 << " MB; camera " << s.camera.completed << " complete, "
              << s.camera.incomplete << " incomplete, " << s.camera.dropped << " dropped\n";
  return live.interrupted() ? kOk : kOk;
}

CommandRegistrar reg_record(52, [](CLI::App& app) {
  auto o = std::make_shared<LiveCliOptions>();
  auto* cmd = app.add_subcommand("record", "Record a session from a live GigE Vision camera and Velodyne");
  addLiveDeviceOptions(cmd, *o);
  cmd->add_option("--out", o->record_dir, "session folder to write (DIR.partial until the end)");
  cmd->add_flag("--json", o->json, "print the totals as JSON");
  cmd->add_flag("--quiet", o->quiet, "no status line");
  cmd->callback([o]() { guarded("record", [&] { return runRecord(*o); }); });
});

CommandRegistrar reg_recover(53, [](CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("recover", "Turn a killed recording's DIR.partial into a valid session DIR");
  cmd->add_option("partial", *dir, "the DIR.partial folder")->required();
  cmd->callback([dir]() {
    guarded("recover", [&] {
      const RecoverReport r = recoverSession(*dir);
      for (const auto& n : r.notes) std::cerr << "note: " << n << "\n";
      std::cout << "recovered " << r.session_dir << ": " << r.frames << " frames (" << r.frames_unreadable
                << " unreadable left out), " << r.packets << " LiDAR packets"
                << (r.pcap_truncated ? " (a cut-short last record left out)" : "") << "\n";
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace thermomap::cli
