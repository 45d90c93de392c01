#pragma once
// Tools > Calibrate rig...: the guided calibration wizard. It drives the same engine as
// `thermomap-cli calibrate` (core/calib): the source and board, the intrinsics capture (detected corners,
// X / Y / size / skew bars, coverage heat map, automatic capture by the SampleSelector plus "take this
// view", the next-pose hint), the intrinsics result (per-view RMS, residuals, outliers with undo,
// undistorted preview), the LiDAR extrinsics (board points per pose, rejected views, condition gauge,
// T_cam_lidar with 1-sigma), the verification (LiDAR on the thermal frame, new beside old, edge-alignment
// score) and the save (calibration.yaml with the nominal kept, HTML and PDF report). Every detection and
// solve runs on a worker with Cancel; the GUI thread only paints.
#include <QImage>
#include <QString>
#include <QWizard>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/calib/board.h"
#include "thermomap/calib/extrinsics.h"
#include "thermomap/calib/intrinsics.h"
#include "thermomap/calib/session_calibration.h"
#include "thermomap/io/calibration.h"

namespace thermomap::gui {

class LiveController;

enum class CalibSourceKind { Folder, Session, Bag, Live };

// Everything the pages share (GUI thread only; workers get copies).
struct CalibState {
  CalibSourceKind kind = CalibSourceKind::Folder;
  QString path;                        // folder, session folder or .bag
  BoardSpec board;
  // Capture
  std::vector<BoardView> views;        // kept views (every detected image of a folder)
  std::vector<QImage> view_images;     // the frame of each kept view (8-bit grey), for residuals and previews
  std::vector<std::string> files;      // folder: every image file (index = BoardView::frame_index)
  std::vector<std::string> missed;     // folder: files without a board
  int width = 0, height = 0;
  std::size_t examined = 0, detected = 0;
  bool capture_done = false;
  bool extrinsics_only = false;        // intrinsics from an existing calibration.yaml, no capture
  // Intrinsics
  std::optional<IntrinsicsResult> intrinsics;
  std::vector<std::size_t> intrinsics_inputs;  // indices into views that were given to the solver
  // Extrinsics (sessions)
  std::optional<SessionExtrinsicsResult> extrinsics;
  bool skip_extrinsics = false;
  // The rig calibration before the wizard (the session's calibration.yaml), when there is one.
  std::optional<RigCalibration> previous;
  // Verification (sessions): the edge-alignment scores and the two projections shown.
  double edge_new = 0, edge_old = 0;
  QImage verify_new, verify_old;
  QString saved_yaml, saved_html, saved_pdf;
};

class CalibWizard : public QWizard {
  Q_OBJECT
 public:
  enum PageId { kSourcePage = 0, kCapturePage, kIntrinsicsPage, kExtrinsicsPage, kVerifyPage, kSavePage };

  // live: the window's live sensors (the Live source is offered when connected); may be null.
  explicit CalibWizard(LiveController* live = nullptr, QWidget* parent = nullptr);
  ~CalibWizard() override;

  CalibState& state() { return *state_; }
  const CalibState& state() const { return *state_; }
  LiveController* live() const { return live_; }

  // Preselects a source (the window's open session, or a test's folder).
  void setSource(CalibSourceKind kind, const QString& path);
  void setBoard(const BoardSpec& board);

  // The longest the GUI thread was kept from its 2 ms heartbeat while the wizard was open, in ms (the
  // wizard's own stall meter, as bench_gui_stall measures; reset by resetStallMeter()).
  double maxStallMs() const;
  void resetStallMeter();

 signals:
  // A page's worker finished (tests and the status line): page id, ok, message.
  void workFinished(int page, bool ok, const QString& message);

 private:
  std::unique_ptr<CalibState> state_;
  LiveController* live_;
  struct StallMeter;
  std::unique_ptr<StallMeter> stall_;
};

}  // namespace thermomap::gui
