#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"

namespace peduncle::cli {

/// A cloud to work on, with the manifest metadata used by --by.
struct CloudRef {
  std::string path, id;
  int trip = 0;
  std::string colour;
  std::string truth;  ///< the cut's truth file: the manifest's, or NAME.truth.json beside it
};

/// CLOUD... or --dataset MANIFEST --split NAME [--subset train|test] [--scale S] (train,
/// evaluate, tune, cutpose).
struct CloudSelection {
  std::vector<std::string> clouds;
  std::string dataset, split, subset;
  void add(CLI::App* sub, const std::string& defaultSubset);
  /// The clouds; a usage error (exit 1) or bad input (exit 2) as an Error with `file` set for
  /// bad input only.
  core::Result<std::vector<CloudRef>> resolve() const;
  /// The manifest's cut distance with --dataset (after resolve()), else the default.
  double cutDistance() const { return m_cutDistance; }
  /// How `command` reports a resolve() error: bad input (exit 2) when it names a file, else a
  /// usage error (exit 1).
  static int fail(const char* command, const core::Error& error);

 private:
  /// Warns on stderr when the first cloud does not look like metres (core::checkUnits).
  static void warnAboutUnits(const std::vector<CloudRef>& refs);
  std::string m_defaultSubset;
  mutable double m_cutDistance = 0.015;
};

}  // namespace peduncle::cli
