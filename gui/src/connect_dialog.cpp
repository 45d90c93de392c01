#include "thermomap/gui/connect_dialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <exception>
#include <vector>

#include "thermomap/sensors/gige_camera.h"
#include "thermomap/sensors/live_lidar.h"

namespace thermomap::gui {

// One camera as listed: what discovery said, and what opening it showed (or why it cannot be used).
struct ConnectDialog::Probe {
  CameraDeviceInfo info;
  int width = 0, height = 0;
  std::string pixel_format, error;
  std::string radiometry;  // the camera's own ("Planck R .. B .." / "temperature-linear ..."), "" if none
};

namespace {
enum CameraColumn { kModel, kSerial, kAddress, kResolution, kPixelFormat, kRadiometry, kState, kColumns };

ConnectDialog::Probe probeCamera(const std::string& device, const CameraDeviceInfo* known) {
  ConnectDialog::Probe p;
  if (known) p.info = *known;
  try {
    GigeCameraOptions o;
    o.device = device;
    o.reconnect = false;
    GigeCamera cam(o);
    p.info = cam.info();
    p.width = cam.width();
    p.height = cam.height();
    p.pixel_format = cam.pixelFormat();
    p.radiometry = cam.radiometrySummary();
    if (p.radiometry.rfind(", radiometric: ", 0) == 0) p.radiometry.erase(0, 15);
  } catch (const std::exception& e) {
    p.error = e.what();
    if (p.info.address.empty() && p.info.id.empty()) p.info.address = device;
  }
  return p;
}

struct Listing {
  std::vector<ConnectDialog::Probe> cameras;
  std::vector<CaptureInterface> interfaces;
  std::string error;
};
}  // namespace

ConnectDialog::ConnectDialog(QWidget* parent) : QDialog(parent) {
  setObjectName("ConnectDialog");
  setWindowTitle(tr("Connect sensors"));
  auto* top = new QVBoxLayout(this);

  auto* camBox = new QGroupBox(tr("Thermal camera (GigE Vision)"), this);
  auto* camLayout = new QVBoxLayout(camBox);
  cameras_ = new QTreeWidget(camBox);
  cameras_->setObjectName("CameraList");
  cameras_->setRootIsDecorated(false);
  cameras_->setHeaderLabels({tr("Model"), tr("Serial"), tr("Address"), tr("Resolution"), tr("Pixel format"),
                                tr("Radiometry"), tr("State")});
  cameras_->header()->setStretchLastSection(true);
  cameras_->setMinimumHeight(110);
  camLayout->addWidget(cameras_);
  auto* addrRow = new QHBoxLayout;
  address_ = new QLineEdit(camBox);
  address_->setObjectName("CameraAddress");
  address_->setPlaceholderText(tr("open by address, device id or serial (e.g. 127.0.0.1: a camera on loopback is not "
                                  "found by broadcast)"));
  probe_button_ = new QPushButton(tr("Add"), camBox);
  probe_button_->setObjectName("ProbeButton");
  refresh_button_ = new QPushButton(tr("Refresh"), camBox);
  refresh_button_->setObjectName("RefreshButton");
  addrRow->addWidget(address_, 1);
  addrRow->addWidget(probe_button_);
  addrRow->addWidget(refresh_button_);
  camLayout->addLayout(addrRow);
  // The settings applied when connecting (the CLI's --width/--height/--pixel-format/--frame-rate/--packet-size).
  auto* camForm = new QFormLayout;
  auto* sizeRow = new QHBoxLayout;
  width_ = new QSpinBox(camBox);
  width_->setObjectName("CameraWidth");
  height_ = new QSpinBox(camBox);
  height_->setObjectName("CameraHeight");
  for (QSpinBox* b : {width_, height_}) {
    b->setRange(0, 4096);
    b->setSpecialValueText(tr("camera's"));
    sizeRow->addWidget(b);
  }
  sizeRow->insertWidget(1, new QLabel(QStringLiteral("x"), camBox));
  sizeRow->addStretch(1);
  camForm->addRow(tr("Size"), sizeRow);
  pixel_format_ = new QComboBox(camBox);
  pixel_format_->setObjectName("CameraPixelFormat");
  pixel_format_->addItems({tr("camera's (Mono16 if offered, else Mono14)"), QStringLiteral("Mono16"), QStringLiteral("Mono14")});
  pixel_format_->setToolTip(tr("16-bit raw counts; Mono8 is refused: an 8-bit image has lost the radiometry"));
  camForm->addRow(tr("Pixel format"), pixel_format_);
  auto* rateRow = new QHBoxLayout;
  frame_rate_ = new QDoubleSpinBox(camBox);
  frame_rate_->setObjectName("CameraFrameRate");
  frame_rate_->setRange(0, 1000);
  frame_rate_->setDecimals(1);
  frame_rate_->setSuffix(tr(" Hz"));
  frame_rate_->setSpecialValueText(tr("camera's"));
  packet_size_ = new QSpinBox(camBox);
  packet_size_->setObjectName("CameraPacketSize");
  packet_size_->setRange(0, 9000);
  packet_size_->setSingleStep(100);
  packet_size_->setSuffix(tr(" B"));
  packet_size_->setSpecialValueText(tr("camera's"));
  packet_size_->setToolTip(tr("GevSCPSPacketSize: up to 9000 with jumbo frames on the camera's network adapter"));
  rateRow->addWidget(frame_rate_);
  rateRow->addWidget(new QLabel(tr("Packet size"), camBox));
  rateRow->addWidget(packet_size_);
  rateRow->addStretch(1);
  camForm->addRow(tr("Frame rate"), rateRow);
  auto* flagRow = new QHBoxLayout;
  resend_ = new QCheckBox(tr("Packet resend"), camBox);
  resend_->setObjectName("CameraResend");
  resend_->setChecked(true);
  reconnect_ = new QCheckBox(tr("Reconnect when lost"), camBox);
  reconnect_->setObjectName("CameraReconnect");
  reconnect_->setChecked(true);
  flagRow->addWidget(resend_);
  flagRow->addWidget(reconnect_);
  flagRow->addStretch(1);
  camForm->addRow(QString(), flagRow);
  camLayout->addLayout(camForm);
  top->addWidget(camBox);

  auto* lidarBox = new QGroupBox(tr("LiDAR (Velodyne)"), this);
  auto* lidarLayout = new QVBoxLayout(lidarBox);
  interfaces_ = new QTreeWidget(lidarBox);
  interfaces_->setObjectName("InterfaceList");
  interfaces_->setRootIsDecorated(false);
  interfaces_->setHeaderLabels({tr("Capture interface"), tr("Addresses"), tr("State")});
  interfaces_->setMinimumHeight(80);
  lidarLayout->addWidget(interfaces_);
  auto* form = new QFormLayout;
  lidar_kind_ = new QComboBox(lidarBox);
  lidar_kind_->setObjectName("LidarKind");
  lidar_kind_->addItems({tr("UDP socket"), tr("Live capture (libpcap)"), tr("No LiDAR")});
  form->addRow(tr("Source"), lidar_kind_);
  bind_ = new QLineEdit(QStringLiteral("0.0.0.0"), lidarBox);
  bind_->setObjectName("LidarBindAddress");
  form->addRow(tr("Bind address"), bind_);
  iface_ = new QComboBox(lidarBox);
  iface_->setObjectName("LidarInterface");
  form->addRow(tr("Interface"), iface_);
  port_ = new QSpinBox(lidarBox);
  port_->setObjectName("LidarPort");
  port_->setRange(1, 65535);
  port_->setValue(2368);
  form->addRow(tr("Data port"), port_);
  position_port_ = new QSpinBox(lidarBox);
  position_port_->setObjectName("LidarPositionPort");
  position_port_->setRange(1, 65535);
  position_port_->setValue(8308);
  form->addRow(tr("Position port"), position_port_);
  lidarLayout->addLayout(form);
  top->addWidget(lidarBox);

  auto* calRow = new QHBoxLayout;
  calRow->addWidget(new QLabel(tr("Rig calibration"), this));
  calibration_ = new QLineEdit(this);
  calibration_->setObjectName("CalibrationPath");
  calibration_->setPlaceholderText(tr("calibration.yaml (its camera size must be the camera's)"));
  auto* browse = new QPushButton(tr("Browse..."), this);
  calRow->addWidget(calibration_, 1);
  calRow->addWidget(browse);
  top->addLayout(calRow);

  state_ = new QLabel(this);
  state_->setObjectName("ConnectState");
  state_->setWordWrap(true);
  top->addWidget(state_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons->button(QDialogButtonBox::Ok)->setText(tr("Connect"));
  top->addWidget(buttons);

  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(refresh_button_, &QPushButton::clicked, this, &ConnectDialog::refresh);
  connect(probe_button_, &QPushButton::clicked, this, [this] { probeAddress(address_->text().trimmed()); });
  connect(address_, &QLineEdit::returnPressed, this, [this] { probeAddress(address_->text().trimmed()); });
  connect(browse, &QPushButton::clicked, this, &ConnectDialog::chooseCalibration);
  connect(lidar_kind_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { updateLidarFields(); });
  connect(interfaces_, &QTreeWidget::itemClicked, this, [this](QTreeWidgetItem* it) {
    const int i = iface_->findText(it->text(0));
    if (i >= 0) iface_->setCurrentIndex(i);
  });
  updateLidarFields();
  resize(860, 680);
}

ConnectDialog::~ConnectDialog() = default;

void ConnectDialog::updateLidarFields() {
  const int k = lidar_kind_->currentIndex();
  bind_->setEnabled(k == 0);
  iface_->setEnabled(k == 1);
  port_->setEnabled(k != 2);
  position_port_->setEnabled(k != 2);
}

void ConnectDialog::chooseCalibration() {
  const QString f = QFileDialog::getOpenFileName(this, tr("Rig calibration"), calibration_->text(),
                                                 tr("Calibration (*.yaml *.yml)"));
  if (!f.isEmpty()) calibration_->setText(f);
}

void ConnectDialog::addCameraRow(const Probe& p) {
  const QString address = QString::fromStdString(p.info.address);
  const QString id = QString::fromStdString(p.info.id);
  for (int i = 0; i < cameras_->topLevelItemCount(); ++i) {  // one row per camera
    QTreeWidgetItem* it = cameras_->topLevelItem(i);
    if ((!address.isEmpty() && it->text(kAddress) == address) || (!id.isEmpty() && it->data(0, Qt::UserRole) == id))
      delete cameras_->takeTopLevelItem(i--);
  }
  auto* it = new QTreeWidgetItem(cameras_);
  it->setText(kModel, QString::fromStdString(p.info.vendor + (p.info.vendor.empty() ? "" : " ") + p.info.model));
  it->setText(kSerial, QString::fromStdString(p.info.serial));
  it->setText(kAddress, address);
  it->setText(kResolution, p.width > 0 ? QString("%1x%2").arg(p.width).arg(p.height) : QString());
  it->setText(kPixelFormat, QString::fromStdString(p.pixel_format));
  it->setText(kRadiometry, p.error.empty() ? (p.radiometry.empty() ? tr("from the calibration")
                                                                   : tr("camera's: %1").arg(QString::fromStdString(p.radiometry)))
                                           : QString());
  it->setText(kState, p.error.empty() ? tr("ready") : QString::fromStdString(p.error));
  it->setToolTip(kState, it->text(kState));
  it->setData(0, Qt::UserRole, id);
  it->setData(0, Qt::UserRole + 1, p.error.empty());
  if (!p.error.empty()) it->setForeground(kState, QBrush(Qt::red));
  if (p.error.empty() && !cameras_->currentItem()) cameras_->setCurrentItem(it);
  for (int c = 0; c < kColumns - 1; ++c) cameras_->resizeColumnToContents(c);
}

void ConnectDialog::refresh() {
  ++pending_;
  refresh_button_->setEnabled(false);
  state_->setText(tr("Looking for cameras and capture interfaces ..."));
  auto* watcher = new QFutureWatcher<Listing>(this);
  connect(watcher, &QFutureWatcher<Listing>::finished, this, [this, watcher] {
    const Listing l = watcher->result();
    watcher->deleteLater();
    --pending_;
    refresh_button_->setEnabled(true);
    for (const Probe& p : l.cameras) addCameraRow(p);
    const QString keep = iface_->currentText();
    interfaces_->clear();
    iface_->clear();
    for (const CaptureInterface& i : l.interfaces) {
      QStringList addrs;
      for (const auto& a : i.addresses) addrs << QString::fromStdString(a);
      auto* it = new QTreeWidgetItem(interfaces_);
      it->setText(0, QString::fromStdString(i.name));
      it->setText(1, addrs.join(", "));
      it->setText(2, QString(i.up ? tr("up") : tr("down")) + (i.loopback ? tr(", loopback") : QString()));
      iface_->addItem(QString::fromStdString(i.name));
    }
    if (const int i = iface_->findText(keep); i >= 0) iface_->setCurrentIndex(i);
    state_->setText(l.error.empty() ? tr("%1 camera(s), %2 capture interface(s)")
                                          .arg(cameras_->topLevelItemCount())
                                          .arg(interfaces_->topLevelItemCount())
                                    : QString::fromStdString(l.error));
    emit listed();
  });
  watcher->setFuture(QtConcurrent::run([]() -> Listing {
    Listing l;
    try {
      for (const CameraDeviceInfo& c : discoverCameras())
        l.cameras.push_back(probeCamera(c.address.empty() ? c.id : c.address, &c));
      l.interfaces = listCaptureInterfaces();
    } catch (const std::exception& e) {
      l.error = e.what();
    }
    return l;
  }));
}

void ConnectDialog::probeAddress(const QString& address) {
  if (address.isEmpty()) return;
  ++pending_;
  state_->setText(tr("Opening %1 ...").arg(address));
  auto* watcher = new QFutureWatcher<Probe>(this);
  connect(watcher, &QFutureWatcher<Probe>::finished, this, [this, watcher, address] {
    const Probe p = watcher->result();
    watcher->deleteLater();
    --pending_;
    addCameraRow(p);
    if (p.error.empty()) {
      for (int i = 0; i < cameras_->topLevelItemCount(); ++i)
        if (cameras_->topLevelItem(i)->text(kAddress) == QString::fromStdString(p.info.address))
          cameras_->setCurrentItem(cameras_->topLevelItem(i));
      state_->setText(tr("%1: %2 %3x%4 %5").arg(address, QString::fromStdString(p.info.model)).arg(p.width).arg(p.height)
                          .arg(QString::fromStdString(p.pixel_format)));
    } else {
      state_->setText(QString::fromStdString(p.error));
    }
    emit probed(address, p.error.empty());
  });
  const std::string dev = address.toStdString();
  watcher->setFuture(QtConcurrent::run([dev] { return probeCamera(dev, nullptr); }));
}

LiveConnection ConnectDialog::connection() const {
  LiveConnection c;
  if (QTreeWidgetItem* it = cameras_->currentItem()) {
    c.camera = it->text(kAddress).toStdString();
    if (c.camera.empty()) c.camera = it->data(0, Qt::UserRole).toString().toStdString();
  } else {
    c.camera = address_->text().trimmed().toStdString();
  }
  const int port = port_->value();
  switch (lidar_kind_->currentIndex()) {
    case 0: {
      const QString bind = bind_->text().trimmed().isEmpty() ? QStringLiteral("0.0.0.0") : bind_->text().trimmed();
      c.lidar = "udp:" + bind.toStdString() + ":" + std::to_string(port);
      break;
    }
    case 1:
      c.lidar = "pcap:" + iface_->currentText().toStdString() + ":" + std::to_string(port);
      break;
    default:
      break;
  }
  c.lidar_position_port = position_port_->value();
  c.calibration = calibration_->text().trimmed().toStdString();
  c.width = width_->value();
  c.height = height_->value();
  c.pixel_format = pixel_format_->currentIndex() == 1 ? "Mono16" : pixel_format_->currentIndex() == 2 ? "Mono14" : "";
  c.frame_rate_hz = frame_rate_->value();
  c.packet_size = packet_size_->value();
  c.packet_resend = resend_->isChecked();
  c.reconnect = reconnect_->isChecked();
  return c;
}

void ConnectDialog::setConnection(const LiveConnection& c) {
  if (!c.camera.empty()) address_->setText(QString::fromStdString(c.camera));
  if (!c.calibration.empty()) calibration_->setText(QString::fromStdString(c.calibration));
  position_port_->setValue(c.lidar_position_port);
  width_->setValue(c.width);
  height_->setValue(c.height);
  pixel_format_->setCurrentIndex(c.pixel_format == "Mono16" ? 1 : c.pixel_format == "Mono14" ? 2 : 0);
  frame_rate_->setValue(c.frame_rate_hz);
  packet_size_->setValue(c.packet_size);
  resend_->setChecked(c.packet_resend);
  reconnect_->setChecked(c.reconnect);
  if (c.lidar.empty()) {
    lidar_kind_->setCurrentIndex(2);
    return;
  }
  try {
    const LiveLidarOptions o = parseLidarSpec(c.lidar);
    port_->setValue(o.stream.data_port);
    if (o.kind == LiveLidarOptions::Kind::Udp) {
      lidar_kind_->setCurrentIndex(0);
      bind_->setText(QString::fromStdString(o.bind_address));
    } else {
      lidar_kind_->setCurrentIndex(1);
      if (iface_->findText(QString::fromStdString(o.interface_name)) < 0) iface_->addItem(QString::fromStdString(o.interface_name));
      iface_->setCurrentText(QString::fromStdString(o.interface_name));
    }
  } catch (const std::exception&) {
    lidar_kind_->setCurrentIndex(0);
  }
}

}  // namespace thermomap::gui
