#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "CliProgress.h"
#include "Commands.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/features/UnitsCheck.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::cli {

namespace {

struct InfoOptions {
  std::string cloud;
  bool json = false;
};

int runInfo(const InfoOptions& o) {
  CliProgress bar(o.json);
  core::ReadOptions readOptions;
  readOptions.validateLabels = false;  // report foreign ids rather than refuse the file
  auto loaded = core::readCloud(o.cloud, readOptions, &bar.progress());
  if (!loaded.ok())
    return failInput(loaded.error());
  const auto& cloud = loaded.value().cloud;
  const auto& info = loaded.value().info;
  const auto& schema = core::LabelSchema::instance();

  nlohmann::ordered_json labels = nlohmann::ordered_json::object();
  const auto counts = cloud.labelCounts();
  for (const auto& c : schema.classes()) {
    auto it = counts.find(c.id);
    labels[c.name] = it == counts.end() ? 0 : it->second;
  }
  std::vector<uint32_t> foreign;
  for (const auto& [id, n] : counts)
    if (!schema.contains(id)) {
      labels[std::to_string(id)] = n;
      foreign.push_back(id);
    }
  const auto box = cloud.bounds();
  nlohmann::ordered_json j;
  j["file"] = o.cloud;
  j["format"] = core::formatName(info.format);
  j["encoding"] = info.encoding;
  j["points"] = cloud.size();
  j["dropped"] = info.dropped;
  j["fields"] = info.fields;
  j["bbox"] = {{"min", {box.min().x(), box.min().y(), box.min().z()}},
               {"max", {box.max().x(), box.max().y(), box.max().z()}}};
  j["labels"] = labels;
  j["label_field"] = info.labelField;
  j["organized"] = info.height > 1;
  j["width"] = info.width;
  j["height"] = info.height;
  const auto& pose = cloud.sensorPose();
  const bool hasPose = pose.known();
  j["has_sensor_pose"] = hasPose;
  if (hasPose) {
    j["sensor_origin"] = {pose.origin.x(), pose.origin.y(), pose.origin.z()};
    j["sensor_orientation_wxyz"] = {pose.orientation.w(), pose.orientation.x(),
                                    pose.orientation.y(), pose.orientation.z()};
  } else {
    j["sensor_origin"] = nullptr;
    j["sensor_orientation_wxyz"] = nullptr;
  }
  j["has_scores"] = info.hasScores;
  j["scale"] = info.scale;
  const auto units = core::checkUnits(cloud);
  j["median_spacing"] = units.medianSpacing;
  if (units.ok()) {
    j["units_warning"] = nullptr;
    j["suggested_scale"] = nullptr;
  } else {
    j["units_warning"] = units.warning;
    j["suggested_scale"] =
        units.suggestedScale > 0 ? nlohmann::ordered_json(units.suggestedScale) : nullptr;
  }

  j["precision_warning"] = units.precision.empty() ? nlohmann::ordered_json(nullptr)
                                                   : nlohmann::ordered_json(units.precision);

  if (o.json) {
    std::cout << j.dump() << "\n";
    return kExitOk;
  }
  std::cout << o.cloud << "\n"
            << "  format    " << j["format"].get<std::string>() << " (" << info.encoding << ")\n"
            << "  points    " << cloud.size();
  if (info.dropped)
    std::cout << "  (" << info.dropped << " NaN/Inf points dropped)";
  std::cout << "\n";
  if (info.height > 1)
    std::cout << "  organized " << info.width << " x " << info.height << " (flattened)\n";
  std::cout << "  fields   ";
  for (const auto& f : info.fields)
    std::cout << " " << f;
  std::cout << "\n"
            << std::setprecision(6) << "  bbox      [" << box.min().x() << ", " << box.min().y()
            << ", " << box.min().z() << "] .. [" << box.max().x() << ", " << box.max().y() << ", "
            << box.max().z() << "]\n"
            << "  sensor    ";
  if (hasPose)
    std::cout << "origin (" << pose.origin.x() << ", " << pose.origin.y() << ", " << pose.origin.z()
              << "), orientation (w x y z) " << pose.orientation.w() << " " << pose.orientation.x()
              << " " << pose.orientation.y() << " " << pose.orientation.z() << "\n";
  else
    std::cout << "none in the file\n";
  if (info.scale != 1.0)
    std::cout << "  scale     " << info.scale << " (coordinates multiplied on reading)\n";
  std::cout << "  spacing   " << units.medianSpacing << " (median to the nearest neighbour)\n";
  if (!units.precision.empty())
    std::cout << "  warning   " << units.precision << "\n";
  if (!units.ok())
    std::cout << "  warning   " << units.warning << "\n";
  std::cout << "  labels    "
            << (info.labelField.empty() ? "(no label field)" : "from '" + info.labelField + "'")
            << "\n";
  for (const auto& [name, n] : labels.items())
    std::cout << "    " << std::left << std::setw(12) << name << n.get<std::size_t>() << "\n";
  if (!foreign.empty())
    std::cout << "  note: ids not in the label schema are listed by number; remap them with "
                 "`peduncle convert --map FROM=TO`\n";
  return kExitOk;
}

}  // namespace

void addInfoCommand(CLI::App& app, Runner& run) {
  auto opts = std::make_shared<InfoOptions>();
  auto* sub = app.add_subcommand("info",
                                 "Summarise a cloud: points, dropped NaNs, fields, "
                                 "bounding box, label counts");
  sub->add_option("CLOUD", opts->cloud, "PLY, PCD or .xyz/.txt cloud")->required();
  sub->add_flag("--json", opts->json, "Print one JSON object to stdout");
  sub->callback([&run, opts] { run = [opts] { return runInfo(*opts); }; });
}

}  // namespace peduncle::cli
