#include <iostream>

#include "CliProgress.h"
#include "Commands.h"
#include "peduncle/core/cloud/LabelMap.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::cli {

namespace {

struct ConvertOptions {
  std::string in, out, map;
  bool ascii = false;
  bool compressed = false;
};

int runConvert(const ConvertOptions& o) {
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
      "convert", "Convert between PLY, PCD and .xyz/.txt, optionally remapping label ids");
  sub->add_option("IN", opts->in, "input cloud")->required();
  sub->add_option("OUT", opts->out, "output cloud (.ply, .pcd, .xyz or .txt)")->required();
  sub->add_option("--map", opts->map,
                  "remap label ids, FROM=TO,... (ids or class names: unlabelled, pepper, "
                  "peduncle, other); unmapped ids pass through");
  sub->add_flag("--ascii", opts->ascii, "write ascii PLY/PCD instead of binary");
  sub->add_flag("--compressed", opts->compressed, "write PCD as binary_compressed");
  sub->callback([&run, opts] { run = [opts] { return runConvert(*opts); }; });
}

}  // namespace peduncle::cli
