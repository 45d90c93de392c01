#pragma once
// Recording while streaming: a session v1 (core/io SessionWriter) written on its own thread behind a bounded
// queue. Adding a frame or packet never waits for the disk: when the queue is full (the disk fell behind) the
// item is dropped, counted, reported and listed in the session's drops.csv. Every item written is flushed to
// the kernel at once, so a stopped, interrupted or killed recorder loses nothing that was written; a killed
// one leaves DIR.partial/, which recoverSession() (thermomap-cli recover) turns into a valid session.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/session.h"
#include "thermomap/io/velodyne.h"
#include "thermomap/io/types.h"

namespace thermomap {

struct RecorderOptions {
  std::string out_dir;                 // the session folder (written as out_dir.partial until finish())
  SessionInfo info;                    // width/height/rates/models as the devices report them
  RigCalibration calibration;
  std::size_t max_queued_frames = 90;  // ~3 s at 30 Hz (59 MB at 640x512)
  std::size_t max_queued_packets = 40000;  // ~50 s of VLP-16 packets
  int source_data_port = kVelodyneDataPort;          // packets arriving on these ports are written to the
  int source_position_port = kVelodynePositionPort;  // session's 2368 / 8308
  std::string camera_description, lidar_description;  // written to recording.yaml
  // The writer thread runs at nice -10 where allowed (root or CAP_SYS_NICE, as a rig computer's recorder
  // often runs): on a loaded machine (a build, a second program) it is then scheduled ahead of them, as
  // nothing there matters more than not losing data. Refused: it stays at the process's priority (reported).
  bool raise_priority = true;
};

struct RecorderStats {
  std::uint64_t frames_received = 0, frames_written = 0, frames_dropped = 0;
  std::uint64_t packets_received = 0, packets_written = 0, packets_dropped = 0;
  std::uint64_t bytes_written = 0;
  std::size_t queued_frames = 0, queued_packets = 0;
  bool failed = false;          // the disk refused a write (full, removed): everything after is dropped
  std::string error;
  double write_cpu_s = 0;       // CPU time of the writer thread
  int writer_nice = 0;          // the writer thread's nice value (-10 when raised)
};

class SessionRecorder {
 public:
  // Creates out_dir.partial (refuses an existing out_dir); throws InputError.
  explicit SessionRecorder(const RecorderOptions& options);
  ~SessionRecorder();  // without finish(): drains what is queued and leaves out_dir.partial
  SessionRecorder(const SessionRecorder&) = delete;
  SessionRecorder& operator=(const SessionRecorder&) = delete;

  void addFrame(const ThermalFramePtr& frame);  // never blocks
  void addLidarPacket(const std::uint8_t* payload, std::size_t size, std::int64_t stamp_ns, int dst_port);
  void addEvent(std::int64_t stamp_ns, const std::string& event);  // device lost / back, listed in events.csv
  // Drains the queue, writes drops.csv / events.csv and session.yaml, renames out_dir.partial to out_dir.
  // Throws InputError if the disk refused (the .partial folder then stays for `recover`).
  void finish();
  RecorderStats stats() const;
  const std::string& partialDir() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct RecoverReport {
  std::string session_dir;
  std::size_t frames = 0, frames_unreadable = 0;  // rows whose PNG was missing or cut short are left out
  std::size_t packets = 0;
  bool pcap_truncated = false;                    // the last record was cut short and left out
  std::vector<std::string> notes;
};

// Turns DIR.partial (a killed recording) into the session DIR with every frame and packet that reached the
// disk; throws InputError naming what is missing when it is not a recording's staging folder.
RecoverReport recoverSession(const std::string& partial_dir);

}  // namespace thermomap
