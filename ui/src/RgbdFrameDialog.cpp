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
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>

#include "JobRunner.h"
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

/// What a conversion needs, copied off the widgets for the worker.
struct FrameJob {
  std::string colour, depth, intrinsics, labels, out;
  double depthScale = 0.001;
};

/// Reads the frame and writes the organized PCD; the error text (file: reason), empty when it
/// worked. Stops before writing when `progress` was cancelled (`cancelled` set).
QString convertFrame(const FrameJob& job, core::Progress* progress, bool* cancelled) {
  core::reportProgress(progress, 0.05, "Reading the intrinsics");
  auto k = core::readIntrinsics(job.intrinsics);
  if (!k.ok())
    return QString::fromStdString(k.error().message());
  core::RgbdOptions options;
  options.depthScale = job.depthScale;
  options.labelsPath = job.labels;
  core::reportProgress(progress, 0.1, "Reading the colour and depth images");
  auto frame = core::readRgbdFrame(job.colour, job.depth, k.value(), options);
  if (!frame.ok())
    return QString::fromStdString(frame.error().message());
  if (core::isCancelled(progress)) {
    if (cancelled)
      *cancelled = true;
    return QString();
  }
  core::reportProgress(progress, 0.7, "Writing " + job.out);
  if (auto st = core::writeRgbdFramePcd(job.out, frame.value()); !st.ok())
    return QString::fromStdString(st.error().message());
  core::reportProgress(progress, 1.0, "Converted");
  return QString();
}

}  // namespace

RgbdFrameDialog::RgbdFrameDialog(QWidget* parent) : QDialog(parent), m_runner(new JobRunner(this)) {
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
  m_progress = new QProgressBar(this);
  m_progress->setObjectName("rgbdProgress");
  m_progress->setRange(0, 100);
  m_progress->setVisible(false);
  m_state = new QLabel(this);
  m_state->setObjectName("rgbdState");
  form->addRow(m_progress);
  form->addRow(m_state);
  connect(m_runner, &JobRunner::progress, this, [this](double fraction, const QString& message) {
    m_progress->setValue(static_cast<int>(fraction * 100.0));
    m_state->setText(message);
  });
  m_buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  m_buttons->button(QDialogButtonBox::Ok)->setText("Convert and open");
  form->addRow(m_buttons);
  connect(m_buttons, &QDialogButtonBox::accepted, this, &RgbdFrameDialog::accept);
  connect(m_buttons, &QDialogButtonBox::rejected, this, &RgbdFrameDialog::reject);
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

namespace {

/// The chosen files, or why they cannot be converted (nothing chosen, not a .pcd output).
QString frameJob(const QString& colour, const QString& depth, const QString& intrinsics,
                 const QString& labels, const QString& out, double scale, FrameJob& job) {
  if (colour.isEmpty() || depth.isEmpty() || intrinsics.isEmpty())
    return "Choose the colour image, the depth image and the intrinsics.";
  if (!out.endsWith(".pcd", Qt::CaseInsensitive))
    return out + ": the organized cloud is written as a .pcd file";
  job = {colour.toStdString(), depth.toStdString(), intrinsics.toStdString(),
         labels.toStdString(), out.toStdString(),   scale};
  return QString();
}

}  // namespace

bool RgbdFrameDialog::convert(QString* error) {
  FrameJob job;
  QString message = frameJob(m_colour->text(), m_depth->text(), m_intrinsics->text(),
                             m_labels->text(), m_output->text(), m_scale->value(), job);
  if (message.isEmpty())
    message = convertFrame(job, nullptr, nullptr);
  if (error)
    *error = message;
  return message.isEmpty();
}

bool RgbdFrameDialog::isConverting() const {
  return m_runner->isRunning();
}

void RgbdFrameDialog::setConverting(bool on) {
  m_progress->setVisible(on);
  m_progress->setValue(0);
  m_buttons->button(QDialogButtonBox::Ok)->setEnabled(!on);
  for (QLineEdit* e : {m_colour, m_depth, m_intrinsics, m_labels, m_output})
    e->setEnabled(!on);
  m_scale->setEnabled(!on);
}

void RgbdFrameDialog::accept() {
  if (isConverting())
    return;
  FrameJob job;
  const QString invalid = frameJob(m_colour->text(), m_depth->text(), m_intrinsics->text(),
                                   m_labels->text(), m_output->text(), m_scale->value(), job);
  auto fail = [this](const QString& error) {
    auto* box = new QMessageBox(QMessageBox::Warning, "Cannot open the RGB-D frame", error,
                                QMessageBox::Ok, this);
    box->setObjectName("rgbdErrorDialog");
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
  };
  if (!invalid.isEmpty()) {
    fail(invalid);
    return;
  }
  struct Outcome {
    QString error;
    bool cancelled = false;
  };
  setConverting(true);
  m_state->setText("Converting...");
  m_runner->start(
      [job](JobRunner::Context& context) {
        Outcome out;
        out.error = convertFrame(job, context.progress(), &out.cancelled);
        return out;
      },
      [this, fail](Outcome out) {
        setConverting(false);
        if (out.cancelled) {
          m_state->setText("Cancelled: nothing was written");
          emit converted(false, QString());
          return;
        }
        if (!out.error.isEmpty()) {
          m_state->setText(QString());
          fail(out.error);
          emit converted(false, out.error);
          return;
        }
        emit converted(true, QString());
        QDialog::accept();
      });
}

void RgbdFrameDialog::reject() {
  if (isConverting()) {
    m_state->setText("Cancelling...");
    m_runner->cancel();
    return;
  }
  QDialog::reject();
}

}  // namespace peduncle::ui
