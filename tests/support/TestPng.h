#pragma once

#include <vtkImageData.h>
#include <vtkPNGWriter.h>
#include <vtkSmartPointer.h>

#include <functional>
#include <string>

namespace peduncle::test {

/// Writes a PNG with VTK whose pixel (u, v) (v counted from the top row) has
/// `value(u, v, channel)`: 8 or 16 bits per channel.
inline void writePng(const std::string& path, int w, int h, int channels, bool sixteen,
                     const std::function<int(int, int, int)>& value) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(w, h, 1);
  image->AllocateScalars(sixteen ? VTK_UNSIGNED_SHORT : VTK_UNSIGNED_CHAR, channels);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      for (int c = 0; c < channels; ++c)  // VTK's rows run bottom to top
        image->SetScalarComponentFromDouble(u, h - 1 - v, 0, c, value(u, v, c));
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  writer->SetFileName(path.c_str());
  writer->SetInputData(image);
  writer->Write();
}

}  // namespace peduncle::test
