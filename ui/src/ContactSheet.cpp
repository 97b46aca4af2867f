#include "peduncle/ui/ContactSheet.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <QBuffer>
#include <QImage>
#include <QPainter>

#include "PointPolyData.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/cloud/FirstView.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::ui {

namespace {

QImage renderCloud(const core::LabeledCloud& cloud, const core::LabelSchema* schema, int size) {
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  auto colours = detail::setPointGeometry(poly, &cloud);
  const bool labels = schema != nullptr;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto* c = labels ? schema->find(cloud.labels()[i]) : nullptr;
    const core::Rgb rgb = labels ? (c ? c->colour : core::Rgb{255, 0, 255}) : cloud.colours()[i];
    colours->SetTypedTuple(static_cast<vtkIdType>(i), rgb.data());
  }
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->SetColorModeToDirectScalars();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(2.0f);
  actor->GetProperty()->LightingOff();
  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->AddActor(actor);
  renderer->SetBackground(0.08, 0.09, 0.11);
  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->AddRenderer(renderer);
  window->SetSize(size, size);
  // The app's first view: the sensor's when the cloud has a pose with the points in front of
  // it (narrowed onto the cloud), else a view framing the whole cloud.
  vtkCamera* cam = renderer->GetActiveCamera();
  const core::FirstView view = core::firstViewOf(cloud, 1.0);
  if (view.kind == core::FirstView::Kind::Framed) {
    cam->SetPosition(view.position.x(), view.position.y(), view.position.z());
    cam->SetFocalPoint(view.focalPoint.x(), view.focalPoint.y(), view.focalPoint.z());
    cam->SetViewAngle(view.viewAngle);
  } else {
    // From the sensor towards the cloud's centre, the angle just wide enough for the cloud.
    const Eigen::Vector3f centre = cloud.bounds().center();
    const float depth = std::max(1e-3f, (centre - view.position).norm());
    const float extent = 0.5f * cloud.bounds().diagonal().norm();
    cam->SetPosition(view.position.x(), view.position.y(), view.position.z());
    cam->SetFocalPoint(centre.x(), centre.y(), centre.z());
    cam->SetViewAngle(
        std::clamp(2.2 * std::atan2(0.7 * extent, depth) * 180.0 / 3.14159265, 10.0, 70.0));
  }
  cam->SetViewUp(view.viewUp.x(), view.viewUp.y(), view.viewUp.z());
  renderer->ResetCameraClippingRange();
  window->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  QImage out(dims[0], dims[1], QImage::Format_RGB888);
  const auto* src = static_cast<const unsigned char*>(img->GetScalarPointer());
  for (int y = 0; y < dims[1]; ++y)  // VTK's rows run bottom to top
    std::memcpy(out.scanLine(dims[1] - 1 - y), src + static_cast<std::size_t>(y) * dims[0] * 3,
                static_cast<std::size_t>(dims[0]) * 3);
  return out;
}

}  // namespace

core::Status renderContactSheet(const std::string& outPng,
                                const std::vector<ContactSheetEntry>& clouds, int columns,
                                int tile) {
  if (clouds.empty())
    return core::Error{outPng, "no clouds for the contact sheet", core::ErrorKind::Invalid};
  const int rows = (static_cast<int>(clouds.size()) + columns - 1) / columns;
  const int cellW = 2 * tile, cellH = tile + 24;
  QImage sheet(columns * cellW, rows * cellH, QImage::Format_RGB32);
  sheet.fill(QColor(20, 23, 28));
  QPainter p(&sheet);
  QFont f = p.font();
  f.setPixelSize(13);
  p.setFont(f);
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    auto loaded = core::readCloud(clouds[k].path);
    if (!loaded.ok())
      return loaded.error();
    // Label colours from the cloud's own schema (a labels.json beside it), else the paper's.
    auto schema = core::LabelSchema::forCloud(clouds[k].path);
    if (!schema.ok())
      return schema.error();
    const int x = static_cast<int>(k % columns) * cellW, y = static_cast<int>(k / columns) * cellH;
    p.drawImage(x, y, renderCloud(loaded.value().cloud, nullptr, tile));
    p.drawImage(x + tile, y, renderCloud(loaded.value().cloud, schema.value().get(), tile));
    p.setPen(QColor(230, 230, 230));
    p.drawText(QRect(x + 6, y + tile, cellW - 12, 24), Qt::AlignLeft | Qt::AlignVCenter,
               QString::fromStdString(clouds[k].caption));
  }
  p.end();
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  sheet.save(&buffer, "PNG");
  return core::writeFileAtomically(
      outPng, std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
}

}  // namespace peduncle::ui
