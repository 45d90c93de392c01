#pragma once
// A bare Velodyne pcap with a folder of 16-bit thermal frames (no session.yaml): where the frames, their
// times and the rig calibration are found, and the two streams read in time order. The rules are in
// docs/session-format.md ("A pcap with a folder of frames"); every error names the file, the row or field,
// and what was expected.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/io/session.h"  // FrameIndexEntry
#include "thermomap/io/types.h"

namespace thermomap {

// Timestamp files looked for inside a frames folder, in this order (the first one present is used):
// timestamps.csv, times.txt, frames.csv. Without any, every file name must be the time in nanoseconds.
const std::vector<std::string>& frameTimestampFileNames();

// A folder of 16-bit greyscale PNG / 16-bit single-sample TIFF frames (.png, .tif, .tiff; other files are
// ignored). Frame times come from
//  (a) a timestamp file in the folder (frameTimestampFileNames()): rows of `time` (the k-th row is the k-th
//      image in natural name order) or `file_or_index,time` (comma or blank separated; an index is the
//      0-based position in natural name order); an optional header names the columns (file/filename/name,
//      index/frame, and the time column: *_ns = nanoseconds, *_s = seconds, time/timestamp/stamp/t = by
//      the values); without a unit in the header a time with a decimal point or exponent means seconds
//      for the whole file, integers mean nanoseconds; '#' starts a comment line;
//  (b) else file names that are the time in nanoseconds (digits only, at least 10: 1699999999123456789.png).
// Every image must have exactly one time, times must differ, every image must be 16-bit single-channel of
// one size. The constructor checks all of it (image headers only) and throws InputError.
class FrameFolder {
 public:
  explicit FrameFolder(const std::string& dir);
  ~FrameFolder();
  FrameFolder(const FrameFolder&) = delete;
  FrameFolder& operator=(const FrameFolder&) = delete;

  const std::string& dir() const;
  // Sorted by time; `index` is the position in that order, `file` is relative to dir().
  const std::vector<FrameIndexEntry>& frames() const;
  int width() const;
  int height() const;
  // Where the times came from: the timestamp file's path, or "file names (nanoseconds)".
  const std::string& timeSource() const;
  // Decodes frame i with its stamp and index; InputError naming the file.
  ThermalFrame readFrame(std::size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Where the parts of a bare pcap are. The frames folder: the one given, else the first of
// <dir>/<pcap stem>/, <dir>/thermal/, <dir>/frames/ that holds image files. The calibration: the one given,
// else the first of <frames>/calibration.yaml, <pcap>.calibration.yaml, <dir>/<stem>.calibration.yaml,
// <dir>/calibration.yaml that exists.
struct PcapFramesLayout {
  std::string pcap;
  std::string frames_dir;   // empty: no folder of frames found
  std::string calibration;  // empty: none found
  std::vector<std::string> frames_dirs_tried;
  std::vector<std::string> calibrations_tried;
  std::vector<std::string> notes;  // e.g. a candidate folder that exists but holds no image files
};
PcapFramesLayout locatePcapFrames(const std::string& pcap, const std::string& frames_dir = "",
                                  const std::string& calibration = "");
// "A, B or C" for messages.
std::string joinAlternatives(const std::vector<std::string>& items);

// Frames of a FrameFolder and sweeps of a pcap merged in time order (a sweep when it is complete, at its end
// time shifted to the camera clock by time_offset_s, t_lidar = t_camera + offset): what the engine's
// SensorSource adapters wrap.
class PcapFramesReader {
 public:
  PcapFramesReader(const std::string& pcap, const std::string& frames_dir, double time_offset_s = 0.0);
  ~PcapFramesReader();
  // Exactly one of frame / scan is set on true; false at the end of both streams.
  bool next(ThermalFramePtr& frame, LidarScanPtr& scan);
  const FrameFolder& frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
