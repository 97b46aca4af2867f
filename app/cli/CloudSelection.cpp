#include "CloudSelection.h"

#include <filesystem>
#include <iostream>

#include "Commands.h"
#include "PipelineOptions.h"

#include "peduncle/core/io/CloudIO.h"
#include "peduncle/core/io/Dataset.h"
#include "peduncle/core/io/TruthFile.h"

namespace peduncle::cli {

void CloudSelection::add(CLI::App* sub, const std::string& defaultSubset) {
  m_defaultSubset = defaultSubset;
  sub->add_option("CLOUD", clouds, "labelled clouds (or use --dataset)");
  sub->add_option("--dataset", dataset, "dataset manifest.json");
  sub->add_option("--split", split, "split of the manifest, for example 50-50 or 79-21");
  sub->add_option("--subset", subset, "train or test (default " + defaultSubset + ")")
      ->check(CLI::IsMember({"train", "test"}));
  addScaleOption(sub);
}

void CloudSelection::warnAboutUnits(const std::vector<CloudRef>& refs) {
  // Clouds of one selection share their units: the first one tells (read once more, quickly).
  if (refs.empty())
    return;
  core::ReadOptions options;
  options.validateLabels = false;
  if (auto loaded = core::readCloud(refs.front().path, options); loaded.ok())
    cli::warnAboutUnits(refs.front().path, loaded.value().cloud);
}

int CloudSelection::fail(const char* command, const core::Error& error) {
  if (!error.file.empty())
    return failInput(error);
  std::cerr << "peduncle " << command << ": " << error.reason << "\n";
  return kExitUsage;
}

core::Result<std::vector<CloudRef>> CloudSelection::resolve() const {
  std::vector<CloudRef> out;
  if (dataset.empty()) {
    if (!split.empty() || !subset.empty())
      return core::Error{"", "--split and --subset need --dataset", core::ErrorKind::Invalid};
    if (clouds.empty())
      return core::Error{"", "give clouds, or --dataset MANIFEST --split NAME",
                         core::ErrorKind::Invalid};
    for (const auto& c : clouds) {
      std::error_code ec;
      const std::string truth = core::truthPathFor(c);
      out.push_back({c, std::filesystem::path(c).filename().string(), 0, "",
                     std::filesystem::exists(truth, ec) ? truth : ""});
    }
    warnAboutUnits(out);
    return out;
  }
  if (!clouds.empty())
    return core::Error{"", "give clouds or --dataset, not both", core::ErrorKind::Invalid};
  if (split.empty())
    return core::Error{"", "--dataset needs --split NAME", core::ErrorKind::Invalid};
  auto d = core::loadManifest(dataset);
  if (!d.ok())
    return d.error();  // carries the file: bad input
  m_cutDistance = d.value().cutDistance;
  auto chosen = d.value().subset(split, subset.empty() ? m_defaultSubset : subset);
  if (!chosen.ok())
    return chosen.error();
  for (const auto* c : chosen.value())
    out.push_back({c->resolvedPath, c->id, c->trip, c->colour, c->resolvedTruth});
  if (out.empty())
    return core::Error{
        dataset,
        "split '" + split + "' has no " + (subset.empty() ? m_defaultSubset : subset) + " clouds",
        core::ErrorKind::Invalid};
  warnAboutUnits(out);
  return out;
}

}  // namespace peduncle::cli
