// Intrinsics capture: the frames with their detected corners, the X / Y / size / skew bars, the coverage heat
// map, the kept-view count (the engine's SampleSelector for streams, every detected image of a folder), "take
// this view", the next-pose hint, and Calibrate enabled only when the coverage suffices (else the reason).
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QVBoxLayout>
#include <filesystem>

#include "calib_pages.h"
#include "thermomap/calib/session_calibration.h"
#include "thermomap/gui/live_controller.h"
#include "thermomap/io/session.h"

namespace thermomap::gui {

namespace {
const char* kBarLabels[4] = {"X", "Y", "Size", "Skew"};

QImage toGray8(const QImage& rgb) { return rgb.convertToFormat(QImage::Format_Grayscale8); }
}  // namespace

CalibCapturePage::CalibCapturePage(QWidget* parent)
    : QWizardPage(parent),
      job_(this),
      slot_(std::make_shared<NewestSlot<CaptureSnapshot>>(66)),
      take_(std::make_shared<std::atomic<bool>>(false)) {
  setObjectName("CalibCapturePage");
  setTitle(tr("Intrinsics: capture board views"));
  setSubTitle(tr("Hold the board still at each pose; follow the dashed outline to fill the bars."));
  setButtonText(QWizard::NextButton, tr("Calibrate"));
  auto* lay = new QHBoxLayout(this);
  auto* left = new QVBoxLayout;
  view_ = new ImageCanvas(this);
  view_->setObjectName("CaptureView");
  left->addWidget(view_, 1);
  hint_ = new QLabel(this);
  hint_->setObjectName("PoseHint");
  hint_->setWordWrap(true);
  hint_->setStyleSheet("font-size: 13pt; font-weight: bold; color: #0a5;");
  left->addWidget(hint_);
  progress_ = new QProgressBar(this);
  progress_->setObjectName("CaptureProgress");
  left->addWidget(progress_);
  status_ = new QLabel(this);
  status_->setObjectName("CaptureStatus");
  status_->setWordWrap(true);
  left->addWidget(status_);
  lay->addLayout(left, 3);

  auto* right = new QVBoxLayout;
  auto* grid = new QGridLayout;
  for (int k = 0; k < 4; ++k) {
    bars_[k] = new QProgressBar(this);
    bars_[k]->setObjectName(QStringLiteral("Bar%1").arg(kBarLabels[k]));
    bars_[k]->setRange(0, 100);
    bars_[k]->setFormat(QStringLiteral("%p %"));
    grid->addWidget(new QLabel(tr(kBarLabels[k]), this), k, 0);
    grid->addWidget(bars_[k], k, 1);
  }
  right->addLayout(grid);
  right->addWidget(new QLabel(tr("Coverage of kept corners"), this));
  heat_ = new HeatMapWidget(this);
  heat_->setObjectName("CoverageHeatMap");
  right->addWidget(heat_);
  count_ = new QLabel(this);
  count_->setObjectName("KeptViews");
  count_->setStyleSheet("font-size: 14pt;");
  right->addWidget(count_);
  take_button_ = new QPushButton(tr("Take this view"), this);
  take_button_->setObjectName("TakeView");
  take_button_->setToolTip(tr("Keep the current detection even if the automatic capture would not"));
  right->addWidget(take_button_);
  stop_live_ = new QPushButton(tr("Finish capture"), this);
  stop_live_->setObjectName("FinishCapture");
  right->addWidget(stop_live_);
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName("CancelWork");
  right->addWidget(cancel_);
  reason_ = new QLabel(this);
  reason_->setObjectName("CalibrateReason");
  reason_->setWordWrap(true);
  reason_->setStyleSheet("color: #b30;");
  right->addWidget(reason_);
  right->addStretch(1);
  lay->addLayout(right, 1);

  connect(take_button_, &QPushButton::clicked, this, [this] { take_->store(true); });
  connect(stop_live_, &QPushButton::clicked, this, &CalibCapturePage::finishLive);
  connect(cancel_, &QPushButton::clicked, this, [this] {
    if (job_.busy()) cancelCapture();
    else startCapture();
  });
}

CalibCapturePage::~CalibCapturePage() {
  if (feed_) {
    std::lock_guard<std::mutex> lock(feed_->m);
    feed_->stop = true;
    feed_->cv.notify_all();
  }
}

void CalibCapturePage::initializePage() { startCapture(); }

void CalibCapturePage::cleanupPage() {
  cancelCapture();
  status_->clear();
}

void CalibCapturePage::cancelCapture() {
  const bool was = job_.busy();
  job_.cancel();
  if (feed_) {
    std::lock_guard<std::mutex> lock(feed_->m);
    feed_->stop = true;
    feed_->cv.notify_all();
  }
  disconnect(live_conn_);
  CalibState& st = calibState(this);
  st.views.clear();
  st.view_images.clear();
  st.capture_done = false;
  if (was) status_->setText(tr("Cancelled: no view kept. Press Run again to capture."));
  cancel_->setText(tr("Run again"));
  take_button_->setEnabled(false);
  stop_live_->setVisible(false);
  updateGate();
}

void CalibCapturePage::finishLive() {
  if (!feed_) return;
  std::lock_guard<std::mutex> lock(feed_->m);
  feed_->stop = true;
  feed_->cv.notify_all();
}

void CalibCapturePage::startCapture() {
  CalibState& st = calibState(this);
  st.views.clear();
  st.view_images.clear();
  st.files.clear();
  st.missed.clear();
  st.capture_done = false;
  st.intrinsics.reset();
  st.extrinsics.reset();
  error_ = false;
  assessment_ = {};
  reason_->clear();
  status_->setText(tr("Detecting..."));
  cancel_->setText(tr("Cancel"));
  progress_->setRange(0, 0);
  const CalibSourceKind kind = st.kind;
  const std::string path = st.path.toStdString();
  const BoardSpec board = st.board;
  take_->store(false);
  take_button_->setEnabled(kind != CalibSourceKind::Folder);
  take_button_->setToolTip(kind == CalibSourceKind::Folder ? tr("Every image of a folder with a board is a view")
                                                           : tr("Keep the current detection"));
  stop_live_->setVisible(kind == CalibSourceKind::Live);
  feed_.reset();
  if (kind == CalibSourceKind::Live) {
    feed_ = std::make_shared<LiveFeed>();
    LiveController* live = calibWizard(this)->live();
    if (live) {
      auto feed = feed_;
      live_conn_ = connect(live->bridge(), &EngineBridge::frameSnapshot, this, [feed](FrameSnapshotPtr s) {
        if (!s || !s->frame) return;
        std::lock_guard<std::mutex> lock(feed->m);
        feed->frame = s->frame;
        feed->cv.notify_all();
      });
    }
  }
  if (kind == CalibSourceKind::Session) {
    try {
      st.previous = SessionReader(path).calibration();
    } catch (const std::exception&) {
      st.previous.reset();  // the pass reports the error
    }
  }
  auto slot = slot_;
  auto take = take_;
  auto feed = feed_;
  auto post = job_.poster();
  QPointer<CalibCapturePage> self(this);
  auto deliver = [post, slot, self] {
    post([slot, self] {
      if (auto s = slot->take(); s && self) self->show(*s);
    });
  };
  job_.start(
      [=](const CalibJob::Token& cancelled) -> CalibJob::Continuation {
        struct Out {
          std::vector<BoardView> views;
          std::vector<QImage> images;
          std::vector<std::string> files, missed;
          std::size_t examined = 0, detected = 0;
          int width = 0, height = 0;
          CaptureSnapshot final;  // the bars, the heat map and the hint of the kept views (not the GUI's work)
        };
        auto out = std::make_shared<Out>();
        std::vector<BoardView> kept;
        auto snapshot = [&](const GrayImage& img, const ChessboardDetection* d, const QString& verdict,
                            std::size_t pos, std::size_t total, bool force) {
          const std::int64_t now = calibNowMs();
          if (!force && !slot->due(now)) return;
          auto s = std::make_shared<CaptureSnapshot>();
          s->image = calibGrayImage(img);
          s->found = d && d->found;
          if (s->found) s->corners = d->corners;
          s->verdict = verdict;
          s->kept = kept;
          s->width = img.width;
          s->height = img.height;
          s->assessment = assessCoverage(kept, board, img.width, img.height);
          s->grid = coverageGrid(kept, img.width, img.height);
          std::optional<BoardView> cur;
          if (s->found) cur = BoardView{d->corners, 0, 0, {}};
          s->hint = nextPoseHint(kept, cur, board, img.width, img.height);
          s->position = pos;
          s->total = total;
          s->examined = out->examined;
          s->detected = out->detected;
          if (slot->offer(s, now)) deliver();
        };
        if (kind == CalibSourceKind::Folder) {
          const ImageFolderViews f = collectImageFolderViews(
              path, board, {}, [&](const FolderImageEvent& e) {
                if (cancelled) return false;
                ++out->examined;
                if (e.detection->found) {
                  ++out->detected;
                  BoardView v;
                  v.corners = e.detection->corners;
                  v.frame_index = e.index;
                  kept.push_back(v);
                  out->images.push_back(toGray8(calibGrayImage(*e.image)));
                }
                snapshot(*e.image, e.detection,
                         e.detection->found ? QObject::tr("board found (%1)").arg(QString::fromStdString(e.detection->method))
                                            : QObject::tr("no board in %1").arg(QString::fromStdString(std::filesystem::path(*e.file).filename().string())),
                         e.index + 1, e.total, true);
                return !cancelled;
              });
          out->views = f.views;
          out->files = f.files;
          out->missed = f.missed;
          out->width = f.width;
          out->height = f.height;
        } else {
          StreamOptions so;
          so.on_frame = [&](const StreamFrameEvent& e) {
            if (cancelled) return StreamAction::kStop;
            ++out->examined;
            const bool found = e.detection && e.detection->found;
            if (found) ++out->detected;
            StreamAction act = StreamAction::kContinue;
            if (found && take->exchange(false)) act = StreamAction::kTake;
            const GrayImage img = GrayImage::fromFrame(*e.frame);
            if (found && (e.verdict == SampleVerdict::kAccepted || act == StreamAction::kTake)) {
              BoardView v;
              v.corners = e.detection->corners;
              v.frame_index = e.position;
              kept.push_back(v);
              out->images.push_back(toGray8(calibGrayImage(img)));
            }
            QString verdict = e.frozen ? QObject::tr("frozen frame (NUC / shutter)") : QString::fromLatin1(toString(e.verdict));
            if (act == StreamAction::kTake) verdict = QObject::tr("taken by hand");
            snapshot(img, e.detection, verdict, e.position, e.total,
                     e.verdict == SampleVerdict::kAccepted || act == StreamAction::kTake);
            return act;
          };
          StreamViews sv;
          if (kind == CalibSourceKind::Session) {
            const SessionReader session(path);
            sv = collectSessionViews(session, board, so);
          } else if (kind == CalibSourceKind::Bag) {
            sv = collectBagViews(path, board, so);
          } else {
            std::uint64_t next_index = 0;
            sv = collectStreamViews(
                [&](std::size_t, ThermalFrame& f) {
                  std::unique_lock<std::mutex> lock(feed->m);
                  feed->cv.wait(lock, [&] { return feed->stop || feed->frame || cancelled; });
                  if (feed->stop || cancelled) return false;
                  f = *feed->frame;
                  feed->frame.reset();
                  f.index = next_index++;
                  return true;
                },
                0, 10.0, board, so);
          }
          out->views = sv.views;
          out->width = sv.width;
          out->height = sv.height;
          out->examined = sv.frames_examined;
          out->detected = sv.frames_with_board;
        }
        if (out->images.size() != out->views.size()) out->images.resize(out->views.size());
        out->final.assessment = assessCoverage(out->views, board, out->width, out->height);
        out->final.grid = coverageGrid(out->views, out->width, out->height);
        out->final.hint = nextPoseHint(out->views, std::nullopt, board, out->width, out->height);
        return [self, out] {
          if (!self) return;
          CalibState& st = calibState(self);
          st.views = out->views;
          st.view_images = out->images;
          st.files = out->files;
          st.missed = out->missed;
          st.width = out->width;
          st.height = out->height;
          st.examined = out->examined;
          st.detected = out->detected;
          st.capture_done = true;
          self->finished(out->final);
        };
      },
      [self](const QString& msg) {
        if (self) self->failed(msg);
      });
  updateGate();
}

void CalibCapturePage::show(const CaptureSnapshot& s) {
  view_->setImage(s.image);
  std::vector<ImageCanvas::Points> pts;
  std::vector<ImageCanvas::Polygon> polys;
  if (s.found) {
    ImageCanvas::Points p;
    for (const auto& c : s.corners) p.pts.emplace_back(c.x(), c.y());
    p.colour = s.verdict == "accepted" || s.verdict == tr("taken by hand") ? QColor(40, 230, 60) : QColor(255, 210, 0);
    pts.push_back(std::move(p));
  }
  if (s.hint.valid) {
    ImageCanvas::Polygon poly;
    for (const auto& c : s.hint.outline) poly.poly << QPointF(c.x(), c.y());
    poly.colour = QColor(0, 220, 255);
    poly.dashed = true;
    polys.push_back(std::move(poly));
  }
  view_->setOverlays(std::move(pts), {}, std::move(polys));
  view_->setCaption(s.verdict);
  for (int k = 0; k < 4; ++k) bars_[k]->setValue(int(std::lround(100 * s.assessment.bars.progress[std::size_t(k)])));
  heat_->setGrid(s.grid);
  count_->setText(tr("%n view(s) kept", "", int(s.kept.size())));
  hint_->setText(s.hint.sentence.empty() ? QString() : tr("Next: %1").arg(QString::fromStdString(s.hint.sentence)));
  if (s.total) {
    progress_->setRange(0, int(s.total));
    progress_->setValue(int(s.position));
  }
  status_->setText(tr("%1 frames examined, board in %2").arg(s.examined).arg(s.detected));
  assessment_ = s.assessment;
  updateGate();
}

void CalibCapturePage::finished(const CaptureSnapshot& f) {
  CalibState& st = calibState(this);
  assessment_ = f.assessment;
  for (int k = 0; k < 4; ++k) bars_[k]->setValue(int(std::lround(100 * assessment_.bars.progress[std::size_t(k)])));
  heat_->setGrid(f.grid);
  view_->setHeatMap(&f.grid);
  count_->setText(tr("%n view(s) kept", "", int(st.views.size())));
  progress_->setRange(0, 1);
  progress_->setValue(1);
  QString msg = tr("Done: board detected in %1 of %2 %3; %4 views kept.")
                    .arg(st.detected)
                    .arg(st.examined)
                    .arg(st.kind == CalibSourceKind::Folder ? tr("images") : tr("frames examined"))
                    .arg(st.views.size());
  if (!st.missed.empty()) {
    QStringList m;
    for (const auto& f : st.missed) m << QString::fromStdString(f);
    msg += tr(" No board in: %1.").arg(m.join(", "));
  }
  status_->setText(msg);
  hint_->setText(assessment_.sufficient ? tr("Coverage is sufficient: press Calibrate.")
                                        : tr("Next: %1").arg(QString::fromStdString(f.hint.sentence)));
  cancel_->setText(tr("Run again"));
  take_button_->setEnabled(false);
  stop_live_->setVisible(false);
  disconnect(live_conn_);
  updateGate();
  emit calibWizard(this)->workFinished(CalibWizard::kCapturePage, true, msg);
}

void CalibCapturePage::failed(const QString& message) {
  error_ = true;
  CalibState& st = calibState(this);
  st.views.clear();
  st.view_images.clear();
  st.capture_done = false;
  progress_->setRange(0, 1);
  progress_->setValue(0);
  status_->setText(tr("Cannot capture: %1").arg(message));
  status_->setStyleSheet("color: #b00;");
  cancel_->setText(tr("Run again"));
  disconnect(live_conn_);
  updateGate();
  emit calibWizard(this)->workFinished(CalibWizard::kCapturePage, false, message);
}

void CalibCapturePage::updateGate() {
  if (!error_) status_->setStyleSheet(QString());
  const CalibState& st = calibState(this);
  QString reason;
  if (error_) {
    reason = tr("Calibrate is disabled: the capture failed (see above).");
  } else if (st.capture_done && st.detected == 0) {
    reason = tr("Calibrate is disabled: no board found in any of the %1 %2. Check the pattern (%3 x %4 inner corners, "
                "not squares) and that the board is warmer or colder than the room.")
                 .arg(st.examined)
                 .arg(st.kind == CalibSourceKind::Folder ? tr("images") : tr("frames"))
                 .arg(st.board.cols)
                 .arg(st.board.rows);
  } else if (!assessment_.sufficient) {
    reason = tr("Calibrate is disabled: %1.").arg(QString::fromStdString(assessment_.reason.empty() ? "no view kept yet"
                                                                                                      : assessment_.reason));
  } else if (job_.busy() && st.kind != CalibSourceKind::Live) {
    reason = tr("Coverage is sufficient; Calibrate is enabled when the pass over the source ends.");
  }
  reason_->setText(reason);
  emit completeChanged();
}

bool CalibCapturePage::isComplete() const {
  const CalibState& st = static_cast<const CalibWizard*>(wizard())->state();
  if (error_ || !assessment_.sufficient) return false;
  if (st.kind == CalibSourceKind::Live) return true;  // Calibrate finishes the live capture first
  return st.capture_done && !job_.busy();
}

bool CalibCapturePage::validatePage() {
  const CalibState& st = calibState(this);
  if (st.kind == CalibSourceKind::Live && job_.busy()) {
    // Finish the live pass; the wizard moves on when its views arrive.
    finishLive();
    auto* w = wizard();
    auto conn = std::make_shared<QMetaObject::Connection>();
    *conn = connect(calibWizard(this), &CalibWizard::workFinished, this, [w, conn](int page, bool ok) {
      if (page != CalibWizard::kCapturePage) return;
      QObject::disconnect(*conn);
      if (ok) w->next();
    });
    return false;
  }
  return st.capture_done && assessment_.sufficient;
}

}  // namespace thermomap::gui
