#include "peduncle/core/cloud/LabelMap.h"

#include <charconv>
#include <sstream>

#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

namespace {

bool parseId(const std::string& token, uint32_t& out) {
  if (token.empty())
    return false;
  auto [p, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  if (ec == std::errc() && p == token.data() + token.size())
    return true;
  if (auto id = LabelSchema::instance().idForName(token)) {
    out = *id;
    return true;
  }
  return false;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos)
    return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

}  // namespace

Result<LabelMap> parseLabelMap(const std::string& text) {
  LabelMap map;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item = trim(item);
    if (item.empty())
      continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      return Error{"", "label map entry '" + item + "' is not FROM=TO", ErrorKind::Invalid};
    uint32_t from = 0, to = 0;
    const std::string a = trim(item.substr(0, eq)), b = trim(item.substr(eq + 1));
    if (!parseId(a, from))
      return Error{"", "label map entry '" + item + "': '" + a + "' is not a label id",
                   ErrorKind::Invalid};
    if (!parseId(b, to))
      return Error{"",
                   "label map entry '" + item + "': '" + b + "' is not a label id or class name (" +
                       LabelSchema::instance().describe() + ")",
                   ErrorKind::Invalid};
    if (map.count(from) && map[from] != to)
      return Error{"", "label map maps " + a + " twice", ErrorKind::Invalid};
    map[from] = to;
  }
  if (map.empty())
    return Error{"", "empty label map (expected FROM=TO,...)", ErrorKind::Invalid};
  return map;
}

std::size_t remapLabels(LabeledCloud& cloud, const LabelMap& map) {
  std::size_t changed = 0;
  for (auto& l : cloud.labels()) {
    auto it = map.find(l);
    if (it != map.end() && it->second != l) {
      l = it->second;
      ++changed;
    }
  }
  return changed;
}

}  // namespace peduncle::core
