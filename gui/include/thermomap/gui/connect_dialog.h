#pragma once
// File > Connect sensors: the GigE Vision cameras Aravis discovers (each opened briefly on a worker to show
// its model, serial, address, resolution and pixel format, or why it cannot be used), a field to open a camera
// by address (a camera on 127.0.0.1 is not found by broadcast), the capture interfaces libpcap can open, the
// LiDAR source (UDP bind address and ports, or a live capture on an interface), the camera settings to apply
// (size, pixel format, frame rate, packet size, resend, reconnect; 0 / "camera's" keeps the camera's own),
// and the rig calibration. A camera with its own radiometric features shows them (they replace the
// calibration's radiometry).
// Refresh lists again. Discovery and probing run on workers; the dialog never blocks the GUI thread.
#include <QDialog>
#include <QString>
#include <memory>

#include "thermomap/gui/live_controller.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;
class QTreeWidget;

namespace thermomap::gui {

class ConnectDialog : public QDialog {
  Q_OBJECT
 public:
  struct Probe;  // one listed camera (connect_dialog.cpp)
  explicit ConnectDialog(QWidget* parent = nullptr);
  ~ConnectDialog() override;

  // The choice as it stands (the selected camera row, else the address field; the LiDAR fields).
  LiveConnection connection() const;
  void setConnection(const LiveConnection& c);  // prefill (the last choice, QSettings)

  QTreeWidget* cameraList() const { return cameras_; }
  QTreeWidget* interfaceList() const { return interfaces_; }
  QLineEdit* addressEdit() const { return address_; }
  QComboBox* lidarKindBox() const { return lidar_kind_; }  // 0 UDP, 1 pcap live, 2 none
  QLineEdit* lidarBindEdit() const { return bind_; }
  QSpinBox* lidarPortBox() const { return port_; }
  QSpinBox* lidarPositionPortBox() const { return position_port_; }
  QComboBox* lidarInterfaceBox() const { return iface_; }
  QLineEdit* calibrationEdit() const { return calibration_; }
  QSpinBox* widthBox() const { return width_; }          // 0: the camera's
  QSpinBox* heightBox() const { return height_; }
  QComboBox* pixelFormatBox() const { return pixel_format_; }  // 0 the camera's (Mono16 if offered), 1 Mono16, 2 Mono14
  QDoubleSpinBox* frameRateBox() const { return frame_rate_; } // 0: the camera's
  QSpinBox* packetSizeBox() const { return packet_size_; }     // 0: the camera's
  QCheckBox* resendBox() const { return resend_; }
  QCheckBox* reconnectBox() const { return reconnect_; }
  bool isBusy() const { return pending_ > 0; }

 public slots:
  void refresh();                              // discover cameras + capture interfaces (worker)
  void probeAddress(const QString& address);   // open this camera briefly and list it (worker)

 signals:
  void listed();                               // a refresh finished
  void probed(const QString& address, bool ok);

 private:
  void addCameraRow(const Probe& p);
  void updateLidarFields();
  void chooseCalibration();

  QTreeWidget* cameras_;
  QTreeWidget* interfaces_;
  QLineEdit* address_;
  QPushButton* probe_button_;
  QPushButton* refresh_button_;
  QComboBox* lidar_kind_;
  QLineEdit* bind_;
  QSpinBox* port_;
  QSpinBox* position_port_;
  QComboBox* iface_;
  QLineEdit* calibration_;
  QSpinBox* width_;
  QSpinBox* height_;
  QComboBox* pixel_format_;
  QDoubleSpinBox* frame_rate_;
  QSpinBox* packet_size_;
  QCheckBox* resend_;
  QCheckBox* reconnect_;
  QLabel* state_;
  int pending_ = 0;
};

}  // namespace thermomap::gui
