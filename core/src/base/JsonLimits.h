#pragma once

// Bounds on the JSON we read from files (manifests, model headers, truth files). Parsing,
// copying and printing a JSON value recurse once per level of nesting, so a file nested
// 100,000 levels deep would exhaust the stack: its depth is measured first, without recursion.

#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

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

/// An integer field as T: a JSON integer (not 1e22, not 2.5) within T's range. nlohmann's get<T>
/// converts whatever number it finds, undefined behaviour when it does not fit; this throws
/// std::out_of_range instead (the caller names the field).
template <typename T>
T jsonInteger(const nlohmann::json& v) {
  static_assert(std::is_integral_v<T>);
  if (v.is_number_unsigned()) {
    const auto u = v.get<uint64_t>();
    if (u <= static_cast<uint64_t>(std::numeric_limits<T>::max()))
      return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const auto i = v.get<int64_t>();
    if constexpr (std::is_signed_v<T>) {
      if (i >= static_cast<int64_t>(std::numeric_limits<T>::min()) &&
          i <= static_cast<int64_t>(std::numeric_limits<T>::max()))
        return static_cast<T>(i);
    } else if (i >= 0 && static_cast<uint64_t>(i) <= std::numeric_limits<T>::max()) {
      return static_cast<T>(i);
    }
  }
  throw std::out_of_range(v.dump().substr(0, 32) + " is not an integer in " +
                          std::to_string(std::numeric_limits<T>::min()) + ".." +
                          std::to_string(std::numeric_limits<T>::max()));
}

/// A finite number that fits a float (1e300 does not: converting it is undefined behaviour).
inline float jsonFloat(const nlohmann::json& v) {
  if (v.is_number()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && std::fabs(d) <= FLT_MAX)
      return static_cast<float>(d);
  }
  throw std::out_of_range(v.dump().substr(0, 32) + " is not a finite number in float range");
}

inline std::vector<float> jsonFloats(const nlohmann::json& v) {
  if (!v.is_array())
    throw std::out_of_range("not an array of numbers");
  std::vector<float> out;
  out.reserve(v.size());
  for (const auto& x : v)
    out.push_back(jsonFloat(x));
  return out;
}

}  // namespace peduncle::core::detail
