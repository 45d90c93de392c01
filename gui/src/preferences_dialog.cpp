#include "thermomap/gui/preferences_dialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSpinBox>
#include <QTabWidget>
#include <QVBoxLayout>
#include <limits>

#include "thermomap/engine/parameters.h"
#include "thermomap/engine/pipeline.h"
#include "thermomap/io/types.h"
#include "thermomap/mapping/colormap.h"

namespace thermomap::gui {

namespace {
ParameterRegistry pipelineRegistry() {
  ParameterRegistry r;
  declarePipelineParameters(r);
  return r;
}

QString editorText(QWidget* w) {
  if (auto* c = qobject_cast<QCheckBox*>(w)) return c->isChecked() ? "true" : "false";
  if (auto* s = qobject_cast<QSpinBox*>(w)) return QString::number(s->value());
  if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) return QString::number(d->value(), 'g', 12);
  if (auto* b = qobject_cast<QComboBox*>(w)) return b->currentText();
  if (auto* e = qobject_cast<QLineEdit*>(w)) return e->text();
  return {};
}

void setEditorText(QWidget* w, const QString& t) {
  if (auto* c = qobject_cast<QCheckBox*>(w)) c->setChecked(t == "true" || t == "1");
  else if (auto* s = qobject_cast<QSpinBox*>(w)) s->setValue(t.toInt());
  else if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) d->setValue(t.toDouble());
  else if (auto* b = qobject_cast<QComboBox*>(w)) b->setCurrentText(t);
  else if (auto* e = qobject_cast<QLineEdit*>(w)) e->setText(t);
}
}  // namespace

std::vector<std::pair<std::string, std::string>> PreferencesDialog::pipelineOverrides() {
  std::vector<std::pair<std::string, std::string>> out;
  QSettings s;
  s.beginGroup("pipeline");
  const ParameterRegistry reg = pipelineRegistry();
  for (const ParamSpec& spec : reg.specs()) {
    const QString key = QString::fromStdString(spec.name);
    if (s.contains(key)) out.emplace_back(spec.name, s.value(key).toString().toStdString());
  }
  return out;
}

PreferencesDialog::PreferencesDialog(QWidget* parent) : QDialog(parent) {
  setObjectName("PreferencesDialog");
  setWindowTitle(tr("Preferences"));
  resize(640, 560);
  auto* layout = new QVBoxLayout(this);
  auto* tabs = new QTabWidget(this);
  layout->addWidget(tabs, 1);

  // Display
  auto* display = new QWidget(tabs);
  auto* dform = new QFormLayout(display);
  palette_ = new QComboBox(display);
  for (const auto& n : colormapNames()) palette_->addItem(QString::fromStdString(n));
  palette_->setCurrentText(QSettings().value("thermal/palette", "iron").toString());
  dform->addRow(tr("Palette (thermal view and map)"), palette_);
  map_point_size_ = new QSpinBox(display);
  map_point_size_->setRange(1, 10);
  map_point_size_->setValue(QSettings().value("map/pointSize", 2).toInt());
  dform->addRow(tr("Map point size (px)"), map_point_size_);
  tabs->addTab(display, tr("Display"));

  // Pipeline parameters, one tab per group, from the registry.
  ParameterRegistry reg = pipelineRegistry();
  for (const auto& [name, text] : pipelineOverrides()) {
    try {
      reg.set(name, text, "settings");
    } catch (const InputError&) {
    }
  }
  QMap<QString, QFormLayout*> groups;
  for (const ParamSpec& spec : reg.specs()) {
    const QString group = QString::fromStdString(spec.group());
    if (!groups.contains(group)) {
      auto* scroll = new QScrollArea(tabs);
      auto* page = new QWidget(scroll);
      groups[group] = new QFormLayout(page);
      scroll->setWidget(page);
      scroll->setWidgetResizable(true);
      tabs->addTab(scroll, group.isEmpty() ? tr("pipeline") : group);
    }
    QFormLayout* form = groups[group];
    QWidget* editor = nullptr;
    const bool bounded = spec.min <= spec.max;
    switch (spec.type) {
      case ParamType::Bool: editor = new QCheckBox(form->parentWidget()); break;
      case ParamType::Int: {
        auto* sb = new QSpinBox(form->parentWidget());
        sb->setRange(bounded ? int(std::max(spec.min, -2e9)) : std::numeric_limits<int>::min(),
                     bounded ? int(std::min(spec.max, 2e9)) : std::numeric_limits<int>::max());
        editor = sb;
        break;
      }
      case ParamType::Double: {
        auto* sb = new QDoubleSpinBox(form->parentWidget());
        sb->setDecimals(6);
        sb->setRange(bounded ? spec.min : -1e12, bounded ? spec.max : 1e12);
        editor = sb;
        break;
      }
      case ParamType::String:
        if (!spec.choices.empty()) {
          auto* cb = new QComboBox(form->parentWidget());
          for (const auto& c : spec.choices) cb->addItem(QString::fromStdString(c));
          editor = cb;
        } else {
          editor = new QLineEdit(form->parentWidget());
        }
        break;
    }
    const QString name = QString::fromStdString(spec.name);
    editor->setObjectName(name);
    editor->setToolTip(QString::fromStdString(spec.description));
    setEditorText(editor, QString::fromStdString(reg.text(spec.name)));
    const QString label = name.mid(name.indexOf('.') + 1);
    auto* l = new QLabel(label, form->parentWidget());
    l->setToolTip(QString::fromStdString(spec.description));
    form->addRow(l, editor);
    editors_.insert(name, editor);
  }

  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel | QDialogButtonBox::RestoreDefaults, this);
  layout->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &PreferencesDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(buttons->button(QDialogButtonBox::RestoreDefaults), &QPushButton::clicked, this, [this] {
    const ParameterRegistry defaults = pipelineRegistry();
    for (const ParamSpec& spec : defaults.specs())
      if (QWidget* w = editors_.value(QString::fromStdString(spec.name)))
        setEditorText(w, QString::fromStdString(defaults.text(spec.name)));
  });
}

bool PreferencesDialog::setParameterText(const QString& name, const QString& text) {
  QWidget* w = editors_.value(name);
  if (!w) return false;
  setEditorText(w, text);
  return true;
}

void PreferencesDialog::accept() {
  ParameterRegistry reg = pipelineRegistry();
  try {
    for (auto it = editors_.constBegin(); it != editors_.constEnd(); ++it)
      reg.set(it.key().toStdString(), editorText(it.value()).toStdString(), "preferences");
  } catch (const InputError& e) {
    QMessageBox::warning(this, tr("Preferences"), QString::fromStdString(e.what()));
    return;
  }
  QSettings s;
  s.setValue("thermal/palette", palette_->currentText());
  s.setValue("map/pointSize", map_point_size_->value());
  s.beginGroup("pipeline");
  for (const ParamSpec& spec : reg.specs()) {
    const QString key = QString::fromStdString(spec.name);
    if (reg.isDefault(spec.name))
      s.remove(key);
    else
      s.setValue(key, QString::fromStdString(reg.text(spec.name)));
  }
  s.endGroup();
  QDialog::accept();
}

}  // namespace thermomap::gui
