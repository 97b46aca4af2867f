#include "ClassOptions.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "peduncle/core/io/Dataset.h"

namespace peduncle::cli {

std::map<uint32_t, std::string> ClassSetup::names() const {
  std::map<uint32_t, std::string> out;
  if (schema->isPaper())
    return out;
  for (const auto& c : schema->classes())
    out[c.id] = c.name;
  return out;
}

void ClassOptions::add(CLI::App* sub, const std::string& what) {
  sub->add_option("--target", target,
                  "the class to find, by name or id (" + what +
                      "; default: the dataset's `target`, else peduncle)");
  sub->add_option("--ignore", ignore,
                  "classes neither positive nor negative, by name or id (comma-separated; "
                  "default: the dataset's `ignore`)")
      ->delimiter(',');
}

core::Result<ClassSetup> ClassOptions::resolve(const CloudSelection& selection) const {
  return resolve(selection.dataset, selection.clouds);
}

core::Result<ClassSetup> ClassOptions::resolve(const std::string& manifest,
                                               const std::vector<std::string>& clouds) const {
  ClassSetup setup;
  std::string datasetTarget;
  std::vector<std::string> datasetIgnore;
  if (!manifest.empty()) {
    auto d = core::loadManifest(manifest, false);
    if (!d.ok())
      return d.error();
    setup.schema = d.value().schema;
    datasetTarget = d.value().target;
    datasetIgnore = d.value().ignore;
  } else if (!clouds.empty()) {
    const std::string beside = core::LabelSchema::besideCloud(clouds.front());
    if (std::filesystem::exists(beside)) {
      std::ifstream in(beside, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      auto schema = core::LabelSchema::fromJson(text.str(), beside);
      if (!schema.ok())
        return schema.error();
      setup.schema = std::make_shared<const core::LabelSchema>(std::move(schema).value());
    }
  }
  if (!setup.schema)
    setup.schema = std::shared_ptr<const core::LabelSchema>(&core::LabelSchema::instance(),
                                                            [](const core::LabelSchema*) {});
  const std::string t = !target.empty() ? target : datasetTarget;
  const std::vector<std::string>& ig = !ignore.empty() ? ignore : datasetIgnore;
  auto roles = setup.schema->roles(t, ig);
  if (!roles.ok())
    return roles.error();  // no file: a usage error, the CLI names the flag
  setup.roles = roles.value();
  setup.explicitRoles = !t.empty() || !ig.empty();
  return setup;
}

}  // namespace peduncle::cli
