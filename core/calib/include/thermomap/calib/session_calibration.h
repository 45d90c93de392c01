#pragma once
// The calibration chain on recorded data: board views from an image folder or from a session's thermal
// stream (detection, stillness and coverage-driven selection), and the extrinsics from a session
// (thermal views + LiDAR sweeps from its pcap). The CLI and the GUI wizard both drive these.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/calib/chessboard.h"
#include "thermomap/calib/extrinsics.h"
#include "thermomap/calib/intrinsics.h"
#include "thermomap/calib/sample_selector.h"

namespace thermomap {

class SessionReader;

struct ImageFolderViews {
  std::vector<BoardView> views;        // one per image with a detected board (source = file name)
  std::vector<std::string> files;      // every image file examined, sorted
  std::vector<std::string> missed;     // files without a detected board
  std::map<std::string, int> methods;  // detection stage -> count
  int width = 0, height = 0;
};

// All images (png, jpg, jpeg, tif, tiff, bmp, pgm) of a folder, sorted by name. Throws InputError when the
// folder is missing, holds no image, or the images differ in size.
ImageFolderViews collectImageFolderViews(const std::string& dir, const BoardSpec& board,
                                         const ChessboardDetectorOptions& detector = {});

struct StreamOptions {
  int stride = 0;                 // examine every stride-th frame; 0 = about 10 frames per second
  std::size_t max_frames = 0;     // 0 = the whole stream
  ChessboardDetectorOptions detector = streamDetectorDefaults();
  SampleSelectorOptions selector;
  std::function<void(double)> progress;  // fraction 0..1, optional

  static ChessboardDetectorOptions streamDetectorDefaults() {
    ChessboardDetectorOptions o;
    // Per-frame cost matters in a stream (a missed frame is replaced by the next still one): no exhaustive
    // search, a half-resolution search first, sub-pixel refinement at full resolution.
    o.try_exhaustive = false;
    o.sb_accuracy = false;
    o.search_scale = 0.5;
    return o;
  }
};

struct StreamViews {
  std::vector<BoardView> views;   // accepted samples, in stream order
  std::size_t frames_examined = 0;
  std::size_t frames_with_board = 0;
  std::size_t frozen_frames = 0;  // bit-identical repeats (NUC / shutter freeze): never trusted as still
  std::map<std::string, std::size_t> verdicts;
  Coverage coverage;
  int width = 0, height = 0;
};

StreamViews collectSessionViews(const SessionReader& session, const BoardSpec& board, const StreamOptions& options);

struct SessionExtrinsicsOptions {
  StreamOptions stream = extrinsicStreamDefaults();
  ExtrinsicsOptions extrinsics;
  std::optional<SE3> initial;     // else the session's nominal value, else its T_cam_lidar

  static StreamOptions extrinsicStreamDefaults() {
    StreamOptions s;
    // Every still pause is a new plane: only reject repeats of the same pause.
    s.selector.min_param_distance = 0.02;
    return s;
  }
};

struct RejectedView {
  std::string source;
  std::string reason;
};

struct SessionExtrinsicsResult {
  ExtrinsicsReport report;
  std::vector<PlaneObservation> observations;
  std::vector<RejectedView> rejected;
  StreamViews stream;
  SE3 initial;
  bool has_truth = false;         // simulated session: groundtruth_calibration.yaml holds the true T_cam_lidar
  SE3 truth;
};

// Throws InputError for unreadable sessions, CalibrationError when the data cannot give an answer.
SessionExtrinsicsResult calibrateSessionExtrinsics(const std::string& session_dir, const PinholeRadTan& camera,
                                                   const BoardSpec& board,
                                                   const SessionExtrinsicsOptions& options = {});

}  // namespace thermomap
