#pragma once

// The readers the fuzz targets and the regression corpus exercise, by name. Each takes a path
// (as every reader of the program does) and reports whether the file loaded and, if it did
// not, the refusal's file and reason.

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "TestPng.h"

#include "peduncle/core/detector/Model.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/io/LabelSidecar.h"
#include "peduncle/core/io/LabelsInPlace.h"
#include "peduncle/core/io/RgbdFrame.h"
#include "peduncle/core/io/TruthFile.h"

namespace peduncle::fuzz {

struct ReaderOutcome {
  bool loaded = false;
  std::string file;    ///< the refusal's file
  std::string reason;  ///< the refusal's reason
};

/// The readers, with the file extension each expects (the text reader goes by it).
struct Reader {
  const char* name;
  const char* extension;
};
inline const std::vector<Reader>& readers() {
  static const std::vector<Reader> all = {{"ply", ".ply"},          {"pcd", ".pcd"},
                                          {"text", ".xyz"},         {"model", ".model"},
                                          {"manifest", ".json"},    {"sidecar", ".labels"},
                                          {"truth", ".truth.json"}, {"rgbd", ".png"},
                                          {"intrinsics", ".json"},  {"patch", ""}};
  return all;
}

template <typename T>
ReaderOutcome outcomeOf(const core::Result<T>& r) {
  if (r.ok())
    return {true, {}, {}};
  return {false, r.error().file, r.error().reason};
}

/// The extension the in-place label writer's target gives an input: its format by its first
/// bytes (PLY, PCD, else a text cloud).
inline const char* patchExtension(const uint8_t* data, std::size_t size) {
  const std::string head(reinterpret_cast<const char*>(data), std::min<std::size_t>(size, 16));
  if (head.rfind("ply", 0) == 0)
    return ".ply";
  if (head.rfind("# .PCD", 0) == 0 || head.rfind("VERSION", 0) == 0 || head.rfind("FIELDS", 0) == 0)
    return ".pcd";
  return ".xyz";
}

/// The in-place label writer (LabelPatch.cpp and the formats' patchers): a cloud that loads
/// gets its labels changed, written into the file and read back, which must give the new
/// labels at the same points (a broken invariant aborts); a file that does not load is handed
/// to the writer too, with a cloud of three points (its parser must not crash on it either).
inline ReaderOutcome runPatch(const std::string& path) {
  auto read = core::readCloud(path);
  if (!read.ok()) {
    core::LabeledCloud three;
    for (int i = 0; i < 3; ++i)
      three.addPoint(Eigen::Vector3f(float(i), 0.0f, 0.0f), core::Rgb{1, 2, 3}, 1);
    (void)core::writeLabelsInPlace(path, three);
    return outcomeOf(read);
  }
  core::LabeledCloud cloud = read.value().cloud;
  for (auto& l : cloud.labels())
    l = l == 1 ? 2 : 1;
  const auto st = core::writeLabelsInPlace(path, cloud, read.value().info.scale);
  if (!st.ok())
    return {false, st.error().file, st.error().reason};
  auto again = core::readCloud(path);
  if (!again.ok() || again.value().cloud.size() != cloud.size() ||
      again.value().cloud.labels() != cloud.labels())
    std::abort();  // the written labels do not read back
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (again.value().cloud.positions()[i] != cloud.positions()[i])
      std::abort();  // a coordinate changed
  return {true, {}, {}};
}

/// The RGB-D frame reader on one PNG: first as colour, depth and label mask at once (every
/// check of readPng and the frame's bit-depth rules); then, when it is a single-channel
/// 16-bit image, as the depth and mask of a frame with a grey colour image of its size, which
/// back-projects every pixel. Intrinsics of the size IHDR declares (1x1 when it is not a PNG).
inline ReaderOutcome runRgbd(const std::string& path) {
  int w = 1, h = 1;
  if (std::ifstream in{path, std::ios::binary}) {
    unsigned char ihdr[24] = {};
    if (in.read(reinterpret_cast<char*>(ihdr), sizeof(ihdr))) {
      auto be = [&](int o) {
        return (uint32_t(ihdr[o]) << 24) | (uint32_t(ihdr[o + 1]) << 16) |
               (uint32_t(ihdr[o + 2]) << 8) | uint32_t(ihdr[o + 3]);
      };
      if (be(16) >= 1 && be(16) <= 16384 && be(20) >= 1 && be(20) <= 16384) {
        w = static_cast<int>(be(16));
        h = static_cast<int>(be(20));
      }
    }
  }
  core::PinholeIntrinsics k;
  k.fx = k.fy = 500;
  k.cx = w / 2.0;
  k.cy = h / 2.0;
  k.width = w;
  k.height = h;
  core::RgbdOptions options;
  options.labelsPath = path;
  auto frame = core::readRgbdFrame(path, path, k, options);
  if (frame.ok())
    return {true, {}, {}};
  const bool depthLike = frame.error().reason.find("16-bit; expected 8") != std::string::npos;
  if (!depthLike || w * h > 256 * 256)
    return outcomeOf(frame);
  // The grey image goes to the temporary folder, never next to the input (a corpus file).
  const std::string grey = (std::filesystem::temp_directory_path() /
                            ("peduncle-fuzz-grey-" + std::to_string(::getpid()) + ".png"))
                               .string();
  test::writePng(grey, w, h, 1, false, [](int u, int v, int) { return (u + v) & 255; });
  auto second = core::readRgbdFrame(grey, path, k, options);
  std::error_code ec;
  std::filesystem::remove(grey, ec);
  if (second.ok()) {
    const auto cloud = second.value().toCloud();
    if (cloud.size() + second.value().missing != std::size_t(w) * std::size_t(h))
      std::abort();  // a pixel neither became a point nor counted as missing
    return {true, {}, {}};
  }
  return outcomeOf(second);
}

/// Runs reader `name` on `path`.
inline ReaderOutcome runReader(const std::string& name, const std::string& path) {
  if (name == "ply" || name == "pcd" || name == "text")
    return outcomeOf(core::readCloud(path));
  if (name == "model")
    return outcomeOf(core::Model::load(path));
  if (name == "manifest")
    return outcomeOf(core::loadManifest(path, false));
  if (name == "sidecar")
    return outcomeOf(core::readSidecar(path));
  if (name == "truth")
    return outcomeOf(core::readTruth(path));
  if (name == "rgbd")
    return runRgbd(path);
  if (name == "intrinsics")
    return outcomeOf(core::readIntrinsics(path));
  if (name == "patch")
    return runPatch(path);
  return {false, path, "no reader named '" + name + "'"};
}

}  // namespace peduncle::fuzz
