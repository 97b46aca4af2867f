#pragma once

// Shared pieces of writing labels into an existing cloud file (internal to peduncle_core).

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "FormatCommon.h"

namespace peduncle::core::detail {

/// Whether `label` is stored exactly by a field of `type` (uchar holds 0..255, float 0..2^24).
bool fitsScalar(ScalarType type, uint32_t label);
/// The type's name for messages ("uchar", "float", ...).
const char* scalarTypeName(ScalarType type);
/// Stores `label` at p as `type`; `swap` writes big-endian data.
void writeLabelScalar(char* p, ScalarType type, uint32_t label, bool swap);
/// The text for `label` in an ascii body whose token was `old`: `old` itself when it already
/// says that number, else the integer with as many decimals as `old` had ("2.000000" ->
/// "3.000000").
std::string labelToken(uint32_t label, std::string_view old);

/// Hands out the cloud's labels in the order of the file's points, checking each point's
/// coordinates against the cloud's (the reader's conversion to float: the same bits) and
/// skipping points with non-finite coordinates (the reader dropped them; they keep theirs).
class LabelFeed {
 public:
  /// `scale`: the factor the reader multiplied the file's coordinates by (1: none).
  LabelFeed(const std::string& path, const LabeledCloud& cloud, float scale = 1.0f)
      : m_path(path), m_cloud(cloud), m_scale(scale) {}

  /// For the next point of the file. Returns false when it does not match the cloud (error()
  /// says why); `keep` is set when the point was dropped on reading and keeps its label.
  bool next(double x, double y, double z, bool& keep, uint32_t& label);
  /// The reason `next` refused, or that the file holds fewer points than the cloud.
  Status finish() const;
  const Error& error() const { return m_error; }
  /// Points of the file with non-finite coordinates (kept as they are).
  std::size_t keptAsIs() const { return m_keptAsIs; }

 private:
  std::size_t m_keptAsIs = 0;
  std::string m_path;
  const LabeledCloud& m_cloud;
  float m_scale = 1.0f;
  std::size_t m_next = 0;
  std::size_t m_row = 0;
  Error m_error;
};

/// Walks the tokens of an ascii body.
class TokenCursor {
 public:
  TokenCursor(const char* begin, const char* end) : m_pos(begin), m_end(end) {}
  bool next(std::string_view& token) {
    while (m_pos < m_end && std::isspace(static_cast<unsigned char>(*m_pos)))
      ++m_pos;
    if (m_pos >= m_end)
      return false;
    const char* start = m_pos;
    while (m_pos < m_end && !std::isspace(static_cast<unsigned char>(*m_pos)))
      ++m_pos;
    token = std::string_view(start, static_cast<std::size_t>(m_pos - start));
    return true;
  }

 private:
  const char* m_pos;
  const char* m_end;
};

/// Checks that every label of `cloud` fits a field of `type` named `field`; the reason if not.
std::string labelsFit(const LabeledCloud& cloud, ScalarType type, const std::string& field);

/// Format back ends of writeLabelsInPlace. `data`/`size` is the whole file as it is now.
Status patchPlyLabels(const std::string& path, const char* data, std::size_t size,
                      const LabeledCloud& cloud, float scale);
Status patchPcdLabels(const std::string& path, const char* data, std::size_t size,
                      const LabeledCloud& cloud, float scale);
/// Text clouds (.xyz/.txt/.pts/.asc) with a class column: only the class tokens change.
Status patchTextLabels(const std::string& path, const char* data, std::size_t size,
                       const LabeledCloud& cloud, float scale);

}  // namespace peduncle::core::detail
