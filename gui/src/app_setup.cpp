#include "thermomap/gui/app_setup.h"

#include <QApplication>
#include <QFile>
#include <QIcon>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>

#include "thermomap/buildinfo/build_info.h"

static void initThermomapResources() { Q_INIT_RESOURCE(thermomap); }

namespace thermomap::gui {

void prepareApplication() {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
}

void configureApplication(QApplication& app, const char* organization) {
  initThermomapResources();  // tm_gui is a static library: register its .qrc explicitly
  QApplication::setOrganizationName(QString::fromLatin1(organization));
  QApplication::setApplicationName(QStringLiteral("ThermoMap"));
  // "0.1.0 (git 0123456789ab)": what `thermomap --version` prints after the name, and the About dialog.
  QApplication::setApplicationVersion(QStringLiteral("%1 (git %2)").arg(QString::fromLatin1(versionString()),
                                                                       QString::fromLatin1(gitRevision())));
  QApplication::setWindowIcon(QIcon(QStringLiteral(":/icons/thermomap.svg")));
  QFile style(QStringLiteral(":/styles/thermomap.qss"));
  if (style.open(QIODevice::ReadOnly)) app.setStyleSheet(QString::fromUtf8(style.readAll()));
}

}  // namespace thermomap::gui
