#pragma once
// Application start-up shared by the thermomap executable and the GUI tests.
class QApplication;

namespace thermomap::gui {

// Before QApplication exists: the OpenGL surface format VTK 9 needs (QVTKOpenGLNativeWidget::defaultFormat())
// and shared OpenGL contexts.
void prepareApplication();
// After: names used by QSettings, the window icon and the style sheet.
void configureApplication(QApplication& app, const char* organization = "ThermoMap");

}  // namespace thermomap::gui
