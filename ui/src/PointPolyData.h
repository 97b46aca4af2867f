#pragma once

// Internal to peduncle_ui: the VTK geometry of a point cloud, shared by the interactive view and
// the offscreen contact sheet.

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <cstring>
#include <numeric>
#include <vector>

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::ui::detail {

/// Fills `poly` with the cloud's points, one vertex cell per point (built directly as offsets +
/// connectivity), and an RGB colour array (uninitialised) set as the point scalars, returned.
/// With `subset`, only those points, in its order (point k of `poly` is cloud point subset[k]).
inline vtkSmartPointer<vtkUnsignedCharArray> setPointGeometry(
    vtkPolyData* poly, const core::LabeledCloud* cloud,
    const std::vector<uint32_t>* subset = nullptr) {
  const vtkIdType n = !cloud   ? 0
                      : subset ? static_cast<vtkIdType>(subset->size())
                               : static_cast<vtkIdType>(cloud->size());
  auto coords = vtkSmartPointer<vtkFloatArray>::New();
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(n);
  if (n && subset) {
    float* out = coords->GetPointer(0);
    for (uint32_t i : *subset) {
      const Eigen::Vector3f& p = cloud->positions()[i];
      *out++ = p.x();
      *out++ = p.y();
      *out++ = p.z();
    }
  } else if (n) {
    std::memcpy(coords->GetPointer(0), cloud->positions().front().data(),
                sizeof(float) * 3 * static_cast<std::size_t>(n));
  }
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetData(coords);
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(n + 1);
  std::iota(offsets->GetPointer(0), offsets->GetPointer(0) + n + 1, vtkIdType{0});
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  connectivity->SetNumberOfValues(n);
  std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + n, vtkIdType{0});
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  verts->SetData(offsets, connectivity);
  auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colours->SetName("colours");
  colours->SetNumberOfComponents(3);
  colours->SetNumberOfTuples(n);
  poly->Initialize();
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->GetPointData()->SetScalars(colours);
  return colours;
}

}  // namespace peduncle::ui::detail
