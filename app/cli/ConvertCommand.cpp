#include <iostream>

#include "CliProgress.h"
#include "Commands.h"
#include "peduncle/core/cloud/LabelMap.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/RgbdFrame.h"

namespace peduncle::cli {

namespace {

struct ConvertOptions {
  std::string in, out, map;
  bool ascii = false;
  bool compressed = false;
  std::vector<std::string> rgbd;  ///< COLOUR.png DEPTH.png
  std::string intrinsics, labels;
  double depthScale = 0.001;
};

int runRgbd(const ConvertOptions& o) {
  // With --rgbd the one positional argument is the output.
  const std::string out = o.out.empty() ? o.in : o.out;
  if (out.empty() || !o.out.empty()) {
    std::cerr << "peduncle convert: --rgbd COLOUR.png DEPTH.png --intrinsics K.json takes one "
                 "output, OUT.pcd\n";
    return kExitUsage;
  }
  if (o.intrinsics.empty()) {
    std::cerr << "peduncle convert: --rgbd needs --intrinsics K.json\n";
    return kExitUsage;
  }
  if (core::formatFromExtension(out) != core::CloudFormat::Pcd) {
    std::cerr << "peduncle convert: " << out
              << ": an RGB-D frame is written as an organized .pcd (PLY and text cannot keep "
                 "its pixel grid)\n";
    return kExitUsage;
  }
  if (!o.map.empty() || o.ascii || o.compressed) {
    std::cerr << "peduncle convert: --map, --ascii and --compressed do not apply to --rgbd\n";
    return kExitUsage;
  }
  if (!(o.depthScale > 0 && o.depthScale <= 1)) {
    std::cerr << "peduncle convert: --depth-scale must be metres per depth unit, above 0 and at "
                 "most 1 (0.001 for millimetres)\n";
    return kExitUsage;
  }
  auto k = core::readIntrinsics(o.intrinsics);
  if (!k.ok())
    return failInput(k.error());
  core::RgbdOptions options;
  options.depthScale = o.depthScale;
  options.labelsPath = o.labels;
  auto frame = core::readRgbdFrame(o.rgbd[0], o.rgbd[1], k.value(), options);
  if (!frame.ok())
    return failInput(frame.error());
  const auto& f = frame.value();
  if (auto st = core::writeRgbdFramePcd(out, f); !st.ok())
    return failInput(st.error());
  std::cerr << "wrote a " << f.width << " x " << f.height << " organized cloud to " << out << " ("
            << f.positions.size() - f.missing << " points with depth, " << f.missing
            << " pixels without: NaN)\n";
  return kExitOk;
}

int runConvert(const ConvertOptions& o) {
  if (!o.rgbd.empty())
    return runRgbd(o);
  if (o.in.empty() || o.out.empty()) {
    std::cerr << "peduncle convert: give IN OUT, or --rgbd COLOUR.png DEPTH.png --intrinsics "
                 "K.json OUT.pcd\n";
    return kExitUsage;
  }
  if (!o.intrinsics.empty() || !o.labels.empty()) {
    std::cerr << "peduncle convert: --intrinsics and --labels go with --rgbd\n";
    return kExitUsage;
  }
  core::LabelMap map;
  if (!o.map.empty()) {
    auto parsed = core::parseLabelMap(o.map);
    if (!parsed.ok()) {
      std::cerr << "peduncle convert: --map: " << parsed.error().reason << "\n";
      return kExitUsage;
    }
    map = parsed.value();
  }
  if (core::formatFromExtension(o.out) == core::CloudFormat::Unknown) {
    std::cerr << "peduncle convert: " << o.out
              << ": cannot tell the output format from the extension (use .ply, .pcd or .xyz)\n";
    return kExitUsage;
  }
  CliProgress bar;
  core::ReadOptions readOptions;
  readOptions.validateLabels = false;  // foreign ids are what --map is for
  auto loaded = core::readCloud(o.in, readOptions, &bar.progress());
  if (!loaded.ok())
    return failInput(loaded.error());
  auto& cloud = loaded.value().cloud;
  const std::size_t changed = map.empty() ? 0 : core::remapLabels(cloud, map);

  core::WriteOptions w;
  w.ascii = o.ascii;
  w.pcdEncoding = o.compressed ? core::PcdEncoding::BinaryCompressed : core::PcdEncoding::Binary;
  if (auto st = core::writeCloud(o.out, cloud, w); !st.ok())
    return failInput(st.error());

  std::cerr << "wrote " << cloud.size() << " points to " << o.out;
  if (loaded.value().info.dropped)
    std::cerr << " (" << loaded.value().info.dropped << " NaN/Inf points dropped)";
  if (!map.empty())
    std::cerr << "; " << changed << " labels remapped";
  std::cerr << "\n";
  const auto& schema = core::LabelSchema::instance();
  for (const auto& [id, n] : cloud.labelCounts())
    if (!schema.contains(id))
      std::cerr << "note: " << n << " points keep label id " << id
                << ", which is not in the label schema (" << schema.describe() << ")\n";
  return kExitOk;
}

}  // namespace

void addConvertCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<ConvertOptions>();
  auto* sub = app.add_subcommand(
      "convert",
      "Convert between PLY, PCD and .xyz/.txt, optionally remapping label ids (and --scale "
      "writes a copy in metres); or turn one RGB-D frame into an organized cloud");
  sub->add_option("IN", opts->in, "input cloud (with --rgbd: the output .pcd)");
  sub->add_option("OUT", opts->out, "output cloud (.ply, .pcd, .xyz or .txt)");
  sub->add_option("--rgbd", opts->rgbd,
                  "COLOUR.png DEPTH.png: one RGB-D frame (8-bit colour, 16-bit depth, 0 = no "
                  "depth) to an organized .pcd in the camera's frame, the sensor pose at the "
                  "origin, NaN where depth is missing. Registered depth is assumed: the depth "
                  "image lies on the colour camera's pixel grid (aligned depth), so one set of "
                  "intrinsics serves both")
      ->expected(2)
      ->type_name("COLOUR DEPTH");
  sub->add_option("--intrinsics", opts->intrinsics,
                  "with --rgbd: pinhole intrinsics JSON {fx, fy, cx, cy, width, height} (pixels), "
                  "or Open3D's PinholeCameraIntrinsic JSON");
  sub->add_option("--depth-scale", opts->depthScale,
                  "with --rgbd: metres per depth unit (default 0.001, millimetres)");
  sub->add_option("--labels", opts->labels,
                  "with --rgbd: a PNG mask of the same size, one class id per pixel, which "
                  "becomes the point labels");
  sub->add_option("--map", opts->map,
                  "remap label ids, FROM=TO,... (ids or class names: unlabelled, pepper, "
                  "peduncle, other); unmapped ids pass through");
  sub->add_flag("--ascii", opts->ascii, "write ascii PLY/PCD instead of binary");
  sub->add_flag("--compressed", opts->compressed, "write PCD as binary_compressed");
  sub->callback([&run, opts] { run = [opts] { return runConvert(*opts); }; });
}

}  // namespace peduncle::cli
