// peduncle-studio: the desktop application. Parses the command line and opens the window.

#include <QApplication>
#include <QCommandLineParser>
#include <QSurfaceFormat>

#include <QFileInfo>
#include <cstdio>

#include "peduncle/core/io/Dataset.h"
#include "peduncle/ui/CloudView.h"
#include "peduncle/ui/ContactSheet.h"
#include "peduncle/ui/MainWindow.h"

int main(int argc, char** argv) {
  QSurfaceFormat::setDefaultFormat(peduncle::ui::CloudView::defaultSurfaceFormat());
  QApplication app(argc, argv);
  QApplication::setOrganizationName("PeduncleStudio");
  QApplication::setApplicationName("Peduncle Studio");
  QApplication::setApplicationVersion(PEDUNCLE_VERSION);

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Peduncle Studio: label, train and review peduncle detection in fused RGB-D clouds.");
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument(
      "CLOUD", "Clouds to open (PLY, PCD, .xyz/.txt); a manifest.json opens its dataset",
      "[CLOUD...]");
  QCommandLineOption contactSheet(
      "contact-sheet",
      "Render the clouds (or the --dataset's clouds) offscreen into a PNG grid and exit.",
      "OUT.png");
  QCommandLineOption dataset("dataset",
                             "Dataset manifest: lists its clouds and opens the first (or, with "
                             "--contact-sheet, renders them).",
                             "MANIFEST");
  QCommandLineOption model("model", "Model file: loaded at start, the open cloud is scored.",
                           "MODEL");
  parser.addOption(contactSheet);
  parser.addOption(dataset);
  parser.addOption(model);
  parser.process(app);

  if (parser.isSet(contactSheet)) {
    std::vector<peduncle::ui::ContactSheetEntry> entries;
    if (parser.isSet(dataset)) {
      auto d = peduncle::core::loadManifest(parser.value(dataset).toStdString());
      if (!d.ok()) {
        std::fprintf(stderr, "peduncle-studio: %s\n", d.error().message().c_str());
        return 2;
      }
      for (const auto& c : d.value().clouds)
        entries.push_back(
            {c.resolvedPath, c.id + "  trip " + std::to_string(c.trip) + "  " + c.colour});
    }
    for (const QString& c : parser.positionalArguments())
      entries.push_back({c.toStdString(), QFileInfo(c).fileName().toStdString()});
    auto st = peduncle::ui::renderContactSheet(parser.value(contactSheet).toStdString(), entries);
    if (!st.ok()) {
      std::fprintf(stderr, "peduncle-studio: %s\n", st.error().message().c_str());
      return 2;
    }
    return 0;
  }

  peduncle::ui::MainWindow window;
  window.show();
  // A .json among the files is a dataset manifest (no cloud format is JSON), as --dataset.
  QStringList clouds;
  QString manifest = parser.isSet(dataset) ? parser.value(dataset) : QString();
  for (const QString& arg : parser.positionalArguments()) {
    if (arg.endsWith(".json", Qt::CaseInsensitive) && manifest.isEmpty())
      manifest = arg;
    else
      clouds << arg;
  }
  if (!manifest.isEmpty())
    window.openDataset(manifest);  // a bad manifest gets a dialog
  if (!clouds.isEmpty())
    window.openFiles(clouds);
  if (parser.isSet(model))
    window.openModel(parser.value(model));  // scores the cloud once it is loaded
  window.checkRecovery();
  return QApplication::exec();
}
