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

// Called after each image of a folder (GUI progress and display). Returning false stops the pass:
// collectImageFolderViews then throws CalibrationCancelled.
struct FolderImageEvent {
  std::size_t index = 0, total = 0;
  const std::string* file = nullptr;
  const GrayImage* image = nullptr;
  const ChessboardDetection* detection = nullptr;
};
using FolderImageCallback = std::function<bool(const FolderImageEvent&)>;

// The image files (png, jpg, jpeg, tif, tiff, bmp, pgm) of a folder, sorted by name. Throws InputError when
// the folder is missing or holds no image.
std::vector<std::string> listBoardImages(const std::string& dir);

// All images of a folder, sorted by name. Throws InputError when the folder is missing, holds no image, or
// the images differ in size.
ImageFolderViews collectImageFolderViews(const std::string& dir, const BoardSpec& board,
                                         const ChessboardDetectorOptions& detector = {},
                                         const FolderImageCallback& on_image = {});

// What a stream pass reports for each examined frame, and what the caller wants next.
struct StreamFrameEvent {
  const ThermalFrame* frame = nullptr;
  const ChessboardDetection* detection = nullptr;  // null for frozen frames
  SampleVerdict verdict = SampleVerdict::kNoBoard;
  bool frozen = false;
  const SampleSelector* selector = nullptr;        // kept views and coverage so far
  std::size_t position = 0, total = 0;             // frame index in the stream, stream length (0: unknown)
};
enum class StreamAction {
  kContinue,
  kTake,   // the operator's "take this view": keep this frame's board even if the selector did not
  kStop,   // cancel: the pass throws CalibrationCancelled
};
using StreamFrameCallback = std::function<StreamAction(const StreamFrameEvent&)>;

struct StreamOptions {
  int stride = 0;                 // examine every stride-th frame; 0 = about 10 frames per second
  std::size_t max_frames = 0;     // 0 = the whole stream
  ChessboardDetectorOptions detector = streamDetectorDefaults();
  SampleSelectorOptions selector;
  std::function<void(double)> progress;  // fraction 0..1, optional
  StreamFrameCallback on_frame;          // optional: display, manual take, cancel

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

// The same pass over any frame stream: frame_at(i, frame) fills the i-th frame (i increasing by the stride)
// and returns false at the end. total: the stream length when known (0 otherwise); rate_hz for the default
// stride.
StreamViews collectStreamViews(const std::function<bool(std::size_t, ThermalFrame&)>& frame_at, std::size_t total,
                               double rate_hz, const BoardSpec& board, const StreamOptions& options);

// A ROS1 bag's thermal topic (the first sensor_msgs/Image topic unless `thermal_topic` names one). The
// frame rate for the default stride comes from the first two frames' stamps.
StreamViews collectBagViews(const std::string& bag_path, const BoardSpec& board, const StreamOptions& options,
                            const std::string& thermal_topic = {});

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
