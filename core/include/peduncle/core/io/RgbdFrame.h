#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// A pinhole camera: focal lengths and principal point in pixels, image size.
struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
};

/// Reads intrinsics from JSON: `{"fx":..,"fy":..,"cx":..,"cy":..,"width":..,"height":..}`, or
/// Open3D's PinholeCameraIntrinsic layout (`width`, `height`, `intrinsic_matrix`: 9 numbers,
/// column-major). Missing keys, non-positive focal lengths and sizes beyond 16,384 pixels are
/// refused with the key named.
Result<PinholeIntrinsics> readIntrinsics(const std::string& path);

struct RgbdOptions {
  /// Metres per depth unit (0.001: millimetres, as RealSense, Kinect and most datasets store it).
  double depthScale = 0.001;
  /// Optional 8- or 16-bit single-channel PNG of the same size: one class id per pixel, which
  /// becomes the point's label.
  std::string labelsPath;
};

/// One RGB-D frame as an organized cloud (row-major, `width` x `height`), in the camera's
/// frame: x right, y down, z forward, metres; the sensor pose is the origin. Pixels without
/// depth (0) have NaN positions.
struct RgbdFrame {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> positions;
  std::vector<Rgb> colours;
  std::vector<uint32_t> labels;
  std::size_t missing = 0;  ///< pixels without depth
  /// The finite points as a LabeledCloud (sensor pose at the origin, marked present).
  LabeledCloud toCloud() const;
};

/// Reads a colour PNG (8-bit grey, RGB or RGBA), a 16-bit single-channel depth PNG registered
/// to the colour image (the same pixel grid: depth already mapped into the colour camera, as
/// RealSense's aligned streams and most datasets store it) and pinhole intrinsics of that
/// camera, and back-projects every pixel. Refuses, naming the file: images that are not PNG,
/// 8-bit or multi-channel depth, sizes that differ from each other or from the intrinsics,
/// images over 64 megapixels.
Result<RgbdFrame> readRgbdFrame(const std::string& colourPng, const std::string& depthPng,
                                const PinholeIntrinsics& intrinsics,
                                const RgbdOptions& options = {});

/// Writes the frame as an organized binary PCD (x y z rgb label, NaN where depth is missing,
/// VIEWPOINT at the origin), atomically. PCL, Open3D and readCloud read it.
Status writeRgbdFramePcd(const std::string& path, const RgbdFrame& frame);

}  // namespace peduncle::core
