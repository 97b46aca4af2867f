#include "FormatCommon.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>

#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core::detail {

std::size_t scalarSize(ScalarType type) {
  switch (type) {
    case ScalarType::Int8:
    case ScalarType::UInt8:
      return 1;
    case ScalarType::Int16:
    case ScalarType::UInt16:
      return 2;
    case ScalarType::Int32:
    case ScalarType::UInt32:
    case ScalarType::Float32:
      return 4;
    case ScalarType::Int64:
    case ScalarType::UInt64:
    case ScalarType::Float64:
      return 8;
  }
  return 0;
}

bool isFloating(ScalarType type) {
  return type == ScalarType::Float32 || type == ScalarType::Float64;
}

namespace {
template <typename T>
T loadAs(const char* p, bool swap) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap)
    std::reverse(bytes, bytes + sizeof(T));
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return v;
}
}  // namespace

double readScalar(const char* p, ScalarType type, bool swap) {
  switch (type) {
    case ScalarType::Int8:
      return static_cast<double>(static_cast<int8_t>(*p));
    case ScalarType::UInt8:
      return static_cast<double>(static_cast<uint8_t>(*p));
    case ScalarType::Int16:
      return static_cast<double>(loadAs<int16_t>(p, swap));
    case ScalarType::UInt16:
      return static_cast<double>(loadAs<uint16_t>(p, swap));
    case ScalarType::Int32:
      return static_cast<double>(loadAs<int32_t>(p, swap));
    case ScalarType::UInt32:
      return static_cast<double>(loadAs<uint32_t>(p, swap));
    case ScalarType::Int64:
      return static_cast<double>(loadAs<int64_t>(p, swap));
    case ScalarType::UInt64:
      return static_cast<double>(loadAs<uint64_t>(p, swap));
    case ScalarType::Float32:
      return static_cast<double>(loadAs<float>(p, swap));
    case ScalarType::Float64:
      return loadAs<double>(p, swap);
  }
  return 0.0;
}

uint8_t channelFromValue(double value, bool unitRange) {
  if (!std::isfinite(value))
    return 0;
  double v = unitRange ? value * 255.0 : value;
  v = std::clamp(v, 0.0, 255.0);
  return static_cast<uint8_t>(std::lround(v));
}

const std::vector<std::string>& labelFieldNames() {
  static const std::vector<std::string> names = {
      "label",        "scalar_Classification", "semanticLabel", "class",
      "scalar_label", "scalar_semanticLabel",  "scalar_class"};
  return names;
}

const std::vector<std::string>& scoreFieldNames() {
  static const std::vector<std::string> names = {"score", "scalar_score"};
  return names;
}

int findField(const std::vector<std::string>& names, const std::vector<std::string>& candidates) {
  for (const auto& c : candidates) {
    auto it = std::find(names.begin(), names.end(), c);
    if (it != names.end())
      return static_cast<int>(it - names.begin());
  }
  return -1;
}

bool parseNumber(const char* begin, const char* end, double& out) {
  if (begin == end)
    return false;
  if (*begin == '+')
    ++begin;  // from_chars rejects a leading '+'
  auto [ptr, ec] = std::from_chars(begin, end, out);
  if (ec == std::errc::result_out_of_range) {
    // Denormals and huge values: fall back to strtod's saturation.
    std::string tmp(begin, end);
    out = std::strtod(tmp.c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && ptr == end;
}

std::vector<std::string> splitWords(std::string_view line) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i])))
      ++i;
    std::size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j])))
      ++j;
    if (j > i)
      words.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool parseSize(const std::string& word, std::size_t& out) {
  if (word.empty() || word[0] == '-')
    return false;
  auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), out);
  return ec == std::errc() && p == word.data() + word.size();
}

void writeAsciiPoints(std::ostream& out, const LabeledCloud& cloud, bool withScores,
                      bool packedColour, const std::vector<WriteOptions::ExtraField>& extras) {
  const auto& pos = cloud.positions();
  const auto& col = cloud.colours();
  const auto& lab = cloud.labels();
  char line[256];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    int len = packedColour ? std::snprintf(line, sizeof(line), "%.9g %.9g %.9g %u %u", pos[i].x(),
                                           pos[i].y(), pos[i].z(), packRgb(col[i]), lab[i])
                           : std::snprintf(line, sizeof(line), "%.9g %.9g %.9g %u %u %u %u",
                                           pos[i].x(), pos[i].y(), pos[i].z(), unsigned{col[i][0]},
                                           unsigned{col[i][1]}, unsigned{col[i][2]}, lab[i]);
    if (withScores)
      len += std::snprintf(line + len, sizeof(line) - static_cast<std::size_t>(len), " %.9g",
                           cloud.scores()[i]);
    for (const auto& extra : extras)
      len += std::snprintf(line + len, sizeof(line) - static_cast<std::size_t>(len), " %u",
                           (*extra.values)[i]);
    line[len++] = '\n';
    out.write(line, len);
  }
}

std::string withCommas(std::size_t n) {
  std::string digits = std::to_string(n);
  std::string out;
  int count = 0;
  for (auto it = digits.rbegin(); it != digits.rend(); ++it) {
    if (count && count % 3 == 0)
      out.push_back(',');
    out.push_back(*it);
    ++count;
  }
  std::reverse(out.begin(), out.end());
  return out;
}

CloudBuilder::CloudBuilder(const std::string& path, const ReadOptions& options,
                           std::size_t expected, bool withScores)
    : m_path(path), m_options(options), m_withScores(withScores) {
  m_cloud.cloud.reserve(expected);
  if (withScores)
    m_scores.reserve(expected);
}

bool CloudBuilder::failLabel(double label) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.9g", label);
  m_error = "label of point " + withCommas(pointsRead() + 1) + " is " + text +
            ", not a non-negative integer class id";
  return false;
}

Result<LoadedCloud> CloudBuilder::finish() {
  auto& cloud = m_cloud.cloud;
  m_cloud.info.dropped = m_dropped;
  if (m_withScores)
    cloud.setScores(std::move(m_scores));
  if (cloud.empty()) {
    if (m_dropped)
      return Error{m_path,
                   "all " + withCommas(m_dropped) +
                       " points have NaN or infinite coordinates; nothing to load",
                   ErrorKind::Format};
    return Error{m_path, "the cloud has no points", ErrorKind::Format};
  }
  if (m_options.validateLabels) {
    const auto& schema = m_options.schema ? *m_options.schema : LabelSchema::instance();
    std::string bad;
    int listed = 0;
    for (const auto& [id, count] : cloud.labelCounts()) {
      if (schema.contains(id))
        continue;
      if (listed++ < 8)
        bad += (bad.empty() ? "" : ", ") + std::to_string(id) + " (" + withCommas(count) +
               (count == 1 ? " point)" : " points)");
    }
    if (listed) {
      if (listed > 8)
        bad += ", ...";
      Error error{m_path,
                  "label values outside the label schema: " + bad + "; the schema has " +
                      schema.describe() + " (remap foreign ids with a label map, FROM=TO)",
                  ErrorKind::Format};
      error.remedy = ErrorRemedy::RemapLabels;
      return error;
    }
  }
  return std::move(m_cloud);
}

}  // namespace peduncle::core::detail
