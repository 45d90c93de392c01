#pragma once
// main() for the GUI tests: VTK's surface format before QApplication, settings in a private folder so a
// test never reads or clobbers the user's preferences.
#include <QApplication>
#include <QSettings>
#include <QTemporaryDir>
#include <QtTest>

#include "thermomap/gui/app_setup.h"

#define THERMOMAP_GUI_TEST_MAIN(TestClass)                                            \
  int main(int argc, char** argv) {                                                   \
    thermomap::gui::prepareApplication();                                             \
    QApplication app(argc, argv);                                                     \
    QTemporaryDir settings_dir;                                                       \
    QSettings::setDefaultFormat(QSettings::IniFormat);                                \
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings_dir.path()); \
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, settings_dir.path()); \
    thermomap::gui::configureApplication(app, "ThermoMapTest");                       \
    TestClass t;                                                                      \
    return QTest::qExec(&t, argc, argv);                                              \
  }
