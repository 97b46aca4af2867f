#include "RgbdFrameDialog.h"

#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>

#include "peduncle/core/io/RgbdFrame.h"

namespace peduncle::ui {

namespace {

QLineEdit* fileRow(QWidget* parent, QFormLayout* form, const QString& label, const QString& filter,
                   bool save, const char* name) {
  auto* edit = new QLineEdit(parent);
  edit->setObjectName(name);
  auto* browse = new QPushButton("Browse...", parent);
  auto* row = new QHBoxLayout;
  row->addWidget(edit, 1);
  row->addWidget(browse);
  form->addRow(label, row);
  QObject::connect(browse, &QPushButton::clicked, parent, [parent, edit, filter, save, label] {
    QSettings settings;
    const QString start =
        edit->text().isEmpty() ? settings.value("lastFolder").toString() : edit->text();
    const QString path = save ? QFileDialog::getSaveFileName(parent, label, start, filter)
                              : QFileDialog::getOpenFileName(parent, label, start, filter);
    if (!path.isEmpty()) {
      edit->setText(path);
      settings.setValue("lastFolder", QFileInfo(path).absolutePath());
    }
  });
  return edit;
}

}  // namespace

RgbdFrameDialog::RgbdFrameDialog(QWidget* parent) : QDialog(parent) {
  setObjectName("rgbdFrameDialog");
  setWindowTitle("Open RGB-D frame");
  auto* form = new QFormLayout(this);
  const QString png = "PNG images (*.png);;All files (*)";
  m_colour = fileRow(this, form, "Colour image", png, false, "rgbdColour");
  m_depth = fileRow(this, form, "Depth image (16-bit)", png, false, "rgbdDepth");
  m_intrinsics = fileRow(this, form, "Intrinsics (JSON)", "JSON (*.json);;All files (*)", false,
                         "rgbdIntrinsics");
  m_labels = fileRow(this, form, "Label mask (optional)", png, false, "rgbdLabels");
  m_scale = new QDoubleSpinBox(this);
  m_scale->setObjectName("rgbdDepthScale");
  m_scale->setDecimals(6);
  m_scale->setRange(0.000001, 1.0);
  m_scale->setSingleStep(0.0001);
  m_scale->setValue(0.001);
  m_scale->setSuffix(" m per unit");
  form->addRow("Depth scale", m_scale);
  m_output = fileRow(this, form, "Organized cloud (PCD)", "PCD (*.pcd)", true, "rgbdOutput");
  auto* note = new QLabel(
      "The depth image must be registered to the colour image (the same pixel grid, as "
      "aligned depth streams store it); the intrinsics are that camera's: fx fy cx cy width "
      "height in pixels. Pixels without depth become NaN points.",
      this);
  note->setWordWrap(true);
  form->addRow(note);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons->button(QDialogButtonBox::Ok)->setText("Convert and open");
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &RgbdFrameDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &RgbdFrameDialog::reject);
  // The output follows the colour image until the user picks one.
  connect(m_colour, &QLineEdit::textChanged, this, [this](const QString& colour) {
    if (m_output->isModified() || colour.isEmpty())
      return;
    const QFileInfo f(colour);
    m_output->setText(f.absolutePath() + "/" + f.completeBaseName() + ".pcd");
  });
}

void RgbdFrameDialog::setColourPath(const QString& path) {
  m_colour->setText(path);
}
void RgbdFrameDialog::setDepthPath(const QString& path) {
  m_depth->setText(path);
}
void RgbdFrameDialog::setIntrinsicsPath(const QString& path) {
  m_intrinsics->setText(path);
}
void RgbdFrameDialog::setLabelsPath(const QString& path) {
  m_labels->setText(path);
}
void RgbdFrameDialog::setDepthScale(double scale) {
  m_scale->setValue(scale);
}
void RgbdFrameDialog::setOutputPath(const QString& path) {
  m_output->setText(path);
  m_output->setModified(true);
}
QString RgbdFrameDialog::outputPath() const {
  return m_output->text();
}

bool RgbdFrameDialog::convert(QString* error) {
  auto fail = [error](const QString& message) {
    if (error)
      *error = message;
    return false;
  };
  if (m_colour->text().isEmpty() || m_depth->text().isEmpty() || m_intrinsics->text().isEmpty())
    return fail("Choose the colour image, the depth image and the intrinsics.");
  const QString out = m_output->text();
  if (!out.endsWith(".pcd", Qt::CaseInsensitive))
    return fail(out + ": the organized cloud is written as a .pcd file");
  auto k = core::readIntrinsics(m_intrinsics->text().toStdString());
  if (!k.ok())
    return fail(QString::fromStdString(k.error().message()));
  core::RgbdOptions options;
  options.depthScale = m_scale->value();
  options.labelsPath = m_labels->text().toStdString();
  auto frame = core::readRgbdFrame(m_colour->text().toStdString(), m_depth->text().toStdString(),
                                   k.value(), options);
  if (!frame.ok())
    return fail(QString::fromStdString(frame.error().message()));
  if (auto st = core::writeRgbdFramePcd(out.toStdString(), frame.value()); !st.ok())
    return fail(QString::fromStdString(st.error().message()));
  return true;
}

void RgbdFrameDialog::accept() {
  QString error;
  if (!convert(&error)) {
    QMessageBox box(QMessageBox::Warning, "Cannot open the RGB-D frame", error, QMessageBox::Ok,
                    this);
    box.setObjectName("rgbdErrorDialog");
    box.exec();
    return;
  }
  QDialog::accept();
}

}  // namespace peduncle::ui
