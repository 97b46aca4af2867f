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

#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::ui::detail {

/// Fills `poly` with the cloud's points, one vertex cell per point (built directly as offsets +
/// connectivity), and an RGB colour array (uninitialised) set as the point scalars, returned.
inline vtkSmartPointer<vtkUnsignedCharArray> setPointGeometry(vtkPolyData* poly,
                                                              const core::LabeledCloud* cloud) {
  const vtkIdType n = cloud ? static_cast<vtkIdType>(cloud->size()) : 0;
  auto coords = vtkSmartPointer<vtkFloatArray>::New();
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(n);
  if (n)
    std::memcpy(coords->GetPointer(0), cloud->positions().front().data(),
                sizeof(float) * 3 * static_cast<std::size_t>(n));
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
