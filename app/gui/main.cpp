// peduncle-studio: the desktop application. Parses the command line and opens the window.

#include <QVTKOpenGLNativeWidget.h>
#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>

#include "peduncle/ui/MainWindow.h"

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudio");
  QApplication::setApplicationName("Peduncle Studio");
  QApplication::setApplicationVersion("0.1.0");

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Peduncle Studio: label, train and review peduncle detection in fused RGB-D clouds.");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument("CLOUD", "Clouds to open (PLY, PCD, .xyz/.txt)", "[CLOUD...]");
  parser.process(app);

  peduncle::ui::MainWindow window;
  window.show();
  const QStringList clouds = parser.positionalArguments();
  if (!clouds.isEmpty())
    window.openFiles(clouds);
  return QApplication::exec();
}
