#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "peduncle/core/base/Error.h"
#include "peduncle/core/cloud/LabeledCloud.h"

namespace peduncle::core {

/// A remapping of label ids, FROM -> TO. Ids not in the map pass through unchanged.
using LabelMap = std::map<uint32_t, uint32_t>;

/// Parses "FROM=TO,FROM=TO" (ids or schema names on either side, e.g. "2=peduncle,1=3").
Result<LabelMap> parseLabelMap(const std::string& text);

/// Applies the map in place; returns the number of points whose label changed.
std::size_t remapLabels(LabeledCloud& cloud, const LabelMap& map);

}  // namespace peduncle::core
