#pragma once

// --target CLASS / --ignore CLASS,...: which class a detector finds and which classes it
// skips, shared by every command that trains or evaluates (train, evaluate, tune, reproduce,
// cutpose).

#include <CLI/CLI.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "CloudSelection.h"
#include "peduncle/core/base/Error.h"
#include "peduncle/core/cloud/LabelSchema.h"
#include "peduncle/core/io/CloudIO.h"

namespace peduncle::cli {

/// The classes in force for a set of clouds.
struct ClassSetup {
  /// The dataset's `labels`, a `labels.json` beside the clouds, else the paper's schema.
  std::shared_ptr<const core::LabelSchema> schema;
  core::ClassRoles roles;
  bool explicitRoles = false;  ///< --target or --ignore was given (or the dataset names them)
  /// Reading with the schema's ids (points to `schema`; keep the setup alive while reading).
  core::ReadOptions read() const {
    core::ReadOptions r;
    r.schema = schema.get();
    return r;
  }
  /// Class names for the model file (empty for the paper's schema).
  std::map<uint32_t, std::string> names() const;
  /// The fruit class of the cut pose (LabelSchema::fruitId, the paper's pepper); an error when
  /// the schema has none.
  core::Result<uint32_t> fruit() const;
};

struct ClassOptions {
  std::string target;
  std::vector<std::string> ignore;

  /// Adds --target and (unless `withIgnore` is false: cutpose, which fits nothing) --ignore to
  /// `sub`; `what` says what the target is for in the help.
  void add(CLI::App* sub, const std::string& what, bool withIgnore = true);
  /// The schema and roles for the clouds `selection` names: the flags first, then the dataset's
  /// `target` and `ignore`, then the schema's default target (peduncle in the paper's).
  core::Result<ClassSetup> resolve(const CloudSelection& selection) const;
  core::Result<ClassSetup> resolve(const std::string& manifest,
                                   const std::vector<std::string>& clouds) const;
  bool given() const { return !target.empty() || !ignore.empty(); }
  /// resolve(), with its error reported as `peduncle COMMAND` reports errors: one naming a file
  /// as bad input, a flag's as a usage error. Empty then, and `exitCode` is set.
  std::optional<ClassSetup> resolveOrReport(const std::string& command, const std::string& manifest,
                                            const std::vector<std::string>& clouds,
                                            int& exitCode) const;
  std::optional<ClassSetup> resolveOrReport(const std::string& command,
                                            const CloudSelection& selection, int& exitCode) const {
    return resolveOrReport(command, selection.dataset, selection.clouds, exitCode);
  }
};

}  // namespace peduncle::cli
