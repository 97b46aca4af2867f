#include "PngImage.h"

#include <unistd.h>
#include <QBuffer>
#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QGuiApplication>
#include <QImage>

#include <memory>

#include "peduncle/core/base/AtomicFile.h"

namespace peduncle::plot::detail {

void ensureGuiApplication() {
  if (QCoreApplication::instance())
    return;
  static int argc = 1;
  static char name[] = "peduncle";
  static char* argv[] = {name, nullptr};
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM"))
    qputenv("QT_QPA_PLATFORM", "offscreen");
  if (qEnvironmentVariableIsEmpty("XDG_RUNTIME_DIR")) {
    // Qt warns without one; a private folder of our own keeps stderr clean.
    const QByteArray dir =
        QDir::tempPath().toUtf8() + "/peduncle-runtime-" + QByteArray::number(getuid());
    QDir().mkpath(QString::fromUtf8(dir));
    QFile::setPermissions(QString::fromUtf8(dir),
                          QFileDevice::ReadOwner | QFileDevice::WriteOwner | QFileDevice::ExeOwner);
    qputenv("XDG_RUNTIME_DIR", dir);
  }
  static std::unique_ptr<QGuiApplication> app(new QGuiApplication(argc, argv));
}

core::Status savePng(const std::string& path, const QImage& image) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!image.save(&buffer, "PNG"))
    return core::Error{path, "cannot encode the PNG image", core::ErrorKind::Internal};
  return core::writeFileAtomically(
      path, std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
}

}  // namespace peduncle::plot::detail
