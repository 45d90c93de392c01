#pragma once
// Preferences: display settings and every pipeline parameter of the engine's one registry (its name, type,
// range and description drive the widgets), kept in QSettings under "pipeline/<name>" (only values that
// differ from the default), and passed to the next run.
#include <QDialog>
#include <QMap>
#include <string>
#include <utility>
#include <vector>

class QComboBox;
class QSpinBox;

namespace thermomap::gui {

class PreferencesDialog : public QDialog {
  Q_OBJECT
 public:
  explicit PreferencesDialog(QWidget* parent = nullptr);

  // The saved pipeline overrides (name, text) for RunOptions::parameters.
  static std::vector<std::pair<std::string, std::string>> pipelineOverrides();
  int parameterCount() const { return int(editors_.size()); }
  // Sets an editor's text (tests); false if the parameter is unknown.
  bool setParameterText(const QString& name, const QString& text);

 public slots:
  void accept() override;  // validates every value through the registry, then saves

 private:
  QMap<QString, QWidget*> editors_;
  QComboBox* palette_;
  QSpinBox* map_point_size_;
};

}  // namespace thermomap::gui
