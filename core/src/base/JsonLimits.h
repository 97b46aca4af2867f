#pragma once

// Bounds on the JSON we read from files (manifests, model headers, truth files). Parsing,
// copying and printing a JSON value recurse once per level of nesting, so a file nested
// 100,000 levels deep would exhaust the stack: its depth is measured first, without recursion.

#include <cstddef>
#include <string_view>

namespace peduncle::core::detail {

/// Deepest nesting our own JSON files use is 4; 64 leaves room for extra keys users add.
constexpr int kMaxJsonDepth = 64;

/// The deepest nesting of arrays and objects outside strings. Stops counting once `limit` is
/// passed (the text is refused then anyway); closers never take it below zero.
inline int jsonNestingDepth(std::string_view text, int limit = kMaxJsonDepth) {
  int depth = 0, deepest = 0;
  bool inString = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest && (deepest = depth) > limit)
        return deepest;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

}  // namespace peduncle::core::detail
