// Save: calibration.yaml into the session (the previous file kept beside it, the nominal extrinsic kept in
// it) or to a file, and the report (HTML and PDF). Written on a worker to temporary names and renamed at the
// end, so a failure or a Cancel leaves nothing half-saved.
#include <QCheckBox>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPointer>
#include <QPushButton>
#include <QRadioButton>
#include <QVBoxLayout>
#include <filesystem>

#include "calib_pages.h"
#include "calib_report.h"

namespace thermomap::gui {

namespace fs = std::filesystem;

CalibSavePage::CalibSavePage(QWidget* parent) : QWizardPage(parent), job_(this) {
  setObjectName("CalibSavePage");
  setTitle(tr("Save"));
  setSubTitle(tr("The rig calibration in the session format, and a report with the figures."));
  setFinalPage(true);
  auto* lay = new QVBoxLayout(this);
  into_session_ = new QRadioButton(tr("Into the session (its calibration.yaml; the previous one kept as "
                                      "calibration.yaml.before-DATE)"), this);
  into_session_->setObjectName("SaveIntoSession");
  to_file_ = new QRadioButton(tr("To a file"), this);
  to_file_->setObjectName("SaveToFile");
  lay->addWidget(into_session_);
  lay->addWidget(to_file_);
  auto* r1 = new QHBoxLayout;
  yaml_path_ = new QLineEdit(this);
  yaml_path_->setObjectName("SaveYamlPath");
  auto* browse = new QPushButton(tr("Browse..."), this);
  r1->addWidget(new QLabel(tr("calibration.yaml"), this));
  r1->addWidget(yaml_path_, 1);
  r1->addWidget(browse);
  lay->addLayout(r1);
  report_ = new QCheckBox(tr("Write the report (HTML and PDF) beside it"), this);
  report_->setObjectName("SaveReport");
  report_->setChecked(true);
  lay->addWidget(report_);
  auto* r2 = new QHBoxLayout;
  report_path_ = new QLineEdit(this);
  report_path_->setObjectName("SaveReportPath");
  report_path_->setReadOnly(true);
  r2->addWidget(new QLabel(tr("report"), this));
  r2->addWidget(report_path_, 1);
  lay->addLayout(r2);
  save_ = new QPushButton(tr("Save"), this);
  save_->setObjectName("SaveCalibration");
  lay->addWidget(save_, 0, Qt::AlignLeft);
  status_ = new QLabel(this);
  status_->setObjectName("SaveStatus");
  status_->setWordWrap(true);
  lay->addWidget(status_);
  lay->addStretch(1);
  auto updatePaths = [this] {
    const CalibState& st = calibState(this);
    if (into_session_->isChecked()) yaml_path_->setText(st.path + "/calibration.yaml");
    yaml_path_->setEnabled(to_file_->isChecked());
    const QFileInfo fi(yaml_path_->text());
    report_path_->setText(fi.path() + "/" + fi.completeBaseName() + "-report.{html,pdf}");
  };
  connect(into_session_, &QRadioButton::toggled, this, updatePaths);
  connect(yaml_path_, &QLineEdit::textChanged, this, updatePaths);
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString p = QFileDialog::getSaveFileName(this, tr("Save calibration"), yaml_path_->text(), tr("YAML (*.yaml)"));
    if (!p.isEmpty()) {
      to_file_->setChecked(true);
      yaml_path_->setText(p);
    }
  });
  connect(save_, &QPushButton::clicked, this, &CalibSavePage::save);
}

void CalibSavePage::initializePage() {
  const CalibState& st = calibState(this);
  saved_ = false;
  status_->clear();
  const bool session = st.kind == CalibSourceKind::Session;
  into_session_->setEnabled(session);
  if (session) {
    into_session_->setChecked(true);
    yaml_path_->setText(st.path + "/calibration.yaml");
  } else {
    to_file_->setChecked(true);
    const QString dir = st.kind == CalibSourceKind::Folder ? st.path : QFileInfo(st.path).path();
    yaml_path_->setText((st.kind == CalibSourceKind::Live || dir.isEmpty() ? QDir::homePath() : dir) + "/calibration.yaml");
  }
  yaml_path_->setEnabled(to_file_->isChecked());
  const QFileInfo fi(yaml_path_->text());
  report_path_->setText(fi.path() + "/" + fi.completeBaseName() + "-report.{html,pdf}");
}

bool CalibSavePage::isComplete() const { return saved_ && !job_.busy(); }

void CalibSavePage::save() {
  CalibState& st = calibState(this);
  if (!st.intrinsics) {
    status_->setText(tr("Nothing to save: no intrinsics."));
    return;
  }
  const QString yaml = yaml_path_->text();
  const QFileInfo fi(yaml);
  const QString base = fi.path() + "/" + fi.completeBaseName() + "-report";
  const QString html = report_->isChecked() ? base + ".html" : QString();
  const QString pdf = report_->isChecked() ? base + ".pdf" : QString();
  RigCalibration rig = st.previous ? *st.previous : RigCalibration{};
  rig.camera = st.intrinsics->camera;
  rig.camera.width = st.width;
  rig.camera.height = st.height;
  if (st.extrinsics && !st.skip_extrinsics) {
    rig.T_cam_lidar = st.extrinsics->report.T_cam_lidar;
    rig.has_nominal = true;
    rig.T_cam_lidar_nominal = st.extrinsics->initial;  // the nominal start, as `calibrate extrinsics` keeps it
  }
  CalibState copy = st;  // the worker's own
  copy.saved_yaml = yaml;
  const bool into_session = into_session_->isChecked();
  save_->setEnabled(false);
  status_->setStyleSheet(QString());
  status_->setText(tr("Saving..."));
  QPointer<CalibSavePage> self(this);
  job_.start(
      [=](const CalibJob::Token&) -> CalibJob::Continuation {
        const std::string y = yaml.toStdString();
        const std::string tmp_yaml = y + ".partial";
        const std::string tmp_html = html.toStdString() + ".partial", tmp_pdf = pdf.toStdString() + ".partial";
        auto cleanup = [&] {
          std::error_code ec;
          fs::remove(tmp_yaml, ec);
          if (!html.isEmpty()) fs::remove(tmp_html, ec);
          if (!pdf.isEmpty()) fs::remove(tmp_pdf, ec);
        };
        std::string backup;
        try {
          if (!fs::is_directory(fs::path(y).parent_path()))
            throw std::runtime_error(fs::path(y).parent_path().string() + ": no such folder");
          saveCalibrationYaml(rig, tmp_yaml);
          (void)loadCalibrationYaml(tmp_yaml);  // what was written reads back
          writeCalibReport(copy, html.isEmpty() ? QString() : QString::fromStdString(tmp_html),
                           pdf.isEmpty() ? QString() : QString::fromStdString(tmp_pdf));
          if (into_session && fs::exists(y)) {
            backup = y + ".before-" + QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss").toStdString();
            fs::copy_file(y, backup, fs::copy_options::overwrite_existing);
          }
          fs::rename(tmp_yaml, y);
          if (!html.isEmpty()) fs::rename(tmp_html, html.toStdString());
          if (!pdf.isEmpty()) fs::rename(tmp_pdf, pdf.toStdString());
        } catch (...) {
          cleanup();
          throw;
        }
        return [self, yaml, html, pdf, backup] {
          if (!self) return;
          CalibState& st = calibState(self);
          st.saved_yaml = yaml;
          st.saved_html = html;
          st.saved_pdf = pdf;
          self->saved_ = true;
          QString msg = tr("Saved %1").arg(yaml);
          if (!backup.empty()) msg += tr(" (previous kept as %1)").arg(QString::fromStdString(backup));
          if (!html.isEmpty()) msg += tr("; report %1 and %2").arg(html, pdf);
          self->status_->setText(msg);
          self->save_->setEnabled(true);
          emit self->completeChanged();
          emit calibWizard(self)->workFinished(CalibWizard::kSavePage, true, msg);
        };
      },
      [self](const QString& msg) {
        if (!self) return;
        self->status_->setText(tr("Not saved: %1").arg(msg));
        self->status_->setStyleSheet("color: #b00;");
        self->save_->setEnabled(true);
        emit calibWizard(self)->workFinished(CalibWizard::kSavePage, false, msg);
      });
}

}  // namespace thermomap::gui
