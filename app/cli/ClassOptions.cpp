#include "ClassOptions.h"

#include <iostream>

#include "Commands.h"
#include "peduncle/core/io/Dataset.h"

namespace peduncle::cli {

std::map<uint32_t, std::string> ClassSetup::names() const {
  return schema->modelNames();
}

core::Result<uint32_t> ClassSetup::fruit() const {
  if (auto id = schema->fruitId())
    return *id;
  return core::Error{"",
                     "the schema has no fruit class (give one class \"role\": \"fruit\", or "
                     "name it pepper or fruit)",
                     core::ErrorKind::Invalid};
}

std::optional<ClassSetup> ClassOptions::resolveOrReport(const std::string& command,
                                                        const std::string& manifest,
                                                        const std::vector<std::string>& clouds,
                                                        int& exitCode) const {
  auto setup = resolve(manifest, clouds);
  if (setup.ok())
    return std::move(setup).value();
  if (!setup.error().file.empty()) {
    exitCode = failInput(setup.error());
  } else {
    std::cerr << "peduncle " << command << ": --target/--ignore: " << setup.error().reason << "\n";
    exitCode = kExitUsage;
  }
  return std::nullopt;
}

void ClassOptions::add(CLI::App* sub, const std::string& what, bool withIgnore) {
  sub->add_option("--target", target,
                  "the class to find, by name or id (" + what +
                      "; default: the dataset's `target`, else peduncle)");
  if (!withIgnore)
    return;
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
    auto schema = core::LabelSchema::forCloud(clouds.front());
    if (!schema.ok())
      return schema.error();
    setup.schema = std::move(schema).value();
  }
  if (!setup.schema)
    setup.schema = core::LabelSchema::paperShared();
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
