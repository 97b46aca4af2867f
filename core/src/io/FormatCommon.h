#pragma once

// Shared pieces of the cloud readers and writers (internal to peduncle_core).

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "peduncle/core/io/CloudIO.h"

namespace peduncle::core::detail {

/// Limits every reader enforces (stated in the README): values per point (the sum of a PCD
/// header's COUNTs, a PLY vertex's properties, a text line's columns) and entries in one PLY
/// list. A header that claims more is refused before anything is allocated for it.
constexpr std::size_t kMaxValuesPerPoint = 4096;
constexpr std::size_t kMaxListLength = 65536;

/// The header comment our writers add when a cloud has a sensor pose that is the identity (a
/// sensor's own frame): PCL writes the identity into every file that has no pose, so without
/// the comment the readers take the identity for "no pose".
constexpr const char* kPosePresentComment = "peduncle sensor_pose present";

/// A copy of a text body with some of its tokens replaced and every other byte (spacing,
/// number text, comments) as it was: the ascii label patchers of PLY, PCD and text clouds.
class TokenSplice {
 public:
  /// `data`/`size`: the whole file; the tokens handed to replace() point into it, in order.
  TokenSplice(const char* data, std::size_t size) : m_data(data), m_size(size) {
    m_out.reserve(size + size / 16);
  }
  /// Puts `text` where `old` is (nothing changes when they are equal).
  void replace(std::string_view old, const std::string& text) {
    if (text == old)
      return;
    const auto start = static_cast<std::size_t>(old.data() - m_data);
    m_out.append(m_data + m_copied, start - m_copied);
    m_out += text;
    m_copied = start + old.size();
  }
  /// The whole file with the replacements.
  std::string finish() {
    m_out.append(m_data + m_copied, m_size - m_copied);
    return std::move(m_out);
  }

 private:
  const char* m_data;
  std::size_t m_size;
  std::size_t m_copied = 0;
  std::string m_out;
};

/// a * b and a + b in size_t; false when the result does not fit.
inline bool checkedMul(std::size_t a, std::size_t b, std::size_t& out) {
  return !__builtin_mul_overflow(a, b, &out);
}
inline bool checkedAdd(std::size_t a, std::size_t b, std::size_t& out) {
  return !__builtin_add_overflow(a, b, &out);
}

enum class ScalarType {
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64
};

std::size_t scalarSize(ScalarType type);
bool isFloating(ScalarType type);

/// Reads one scalar stored at p; `swap` reverses the byte order (big-endian data).
double readScalar(const char* p, ScalarType type, bool swap);

/// The raw 32 bits at p (for packed rgb/rgba fields, whatever their declared type).
inline uint32_t readBits32(const char* p, bool swap) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return swap ? __builtin_bswap32(v) : v;
}

inline Rgb unpackRgb(uint32_t packed) {
  return Rgb{static_cast<uint8_t>((packed >> 16) & 0xffu),
             static_cast<uint8_t>((packed >> 8) & 0xffu), static_cast<uint8_t>(packed & 0xffu)};
}
inline uint32_t packRgb(const Rgb& c) {
  return (uint32_t{c[0]} << 16) | (uint32_t{c[1]} << 8) | uint32_t{c[2]};
}

/// A colour channel stored as a number: 0..255 for integer types, 0..1 for floating types.
uint8_t channelFromValue(double value, bool unitRange);

/// Names accepted for the label field, in order of preference.
const std::vector<std::string>& labelFieldNames();
/// Names accepted for the score field.
const std::vector<std::string>& scoreFieldNames();

/// Index in `names` of the first of `candidates` present, or -1.
int findField(const std::vector<std::string>& names, const std::vector<std::string>& candidates);

/// Parses a decimal number (also nan/inf) from [begin, end); false when it is not one.
bool parseNumber(const char* begin, const char* end, double& out);

/// Collects points from a reader: drops non-finite positions (counting them), converts and
/// checks labels, and produces the final LoadedCloud or an error naming the problem.
class CloudBuilder {
 public:
  CloudBuilder(const std::string& path, const ReadOptions& options, std::size_t expected,
               bool withScores);

  /// `label` as read from the file (any numeric type); NaN means "no label field".
  /// Returns false when the label is not a non-negative integer (error() says why).
  bool add(float x, float y, float z, const Rgb& colour, double label, float score = 0.0f) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++m_dropped;
      return true;
    }
    uint32_t id = 0;
    if (!std::isnan(label) || m_labelIsNanError) {
      if (!(label >= 0.0 && label <= 4294967295.0) || label != std::floor(label))
        return failLabel(label);
      id = static_cast<uint32_t>(label);
    }
    m_cloud.cloud.addPoint(Eigen::Vector3f(x, y, z), colour, id);
    if (m_withScores)
      m_scores.push_back(score);
    return true;
  }
  /// Call once the reader knows the file has a label field: a NaN label is then an error.
  void requireLabels() { m_labelIsNanError = true; }

  std::size_t pointsRead() const { return m_cloud.cloud.size() + m_dropped; }
  CloudFileInfo& info() { return m_cloud.info; }
  LabeledCloud& cloud() { return m_cloud.cloud; }
  const std::string& error() const { return m_error; }

  /// Final checks (empty cloud, labels outside the schema) and the result.
  Result<LoadedCloud> finish();

 private:
  bool failLabel(double label);

  std::string m_path;
  ReadOptions m_options;
  LoadedCloud m_cloud;
  std::vector<float> m_scores;
  std::size_t m_dropped = 0;
  bool m_withScores = false;
  bool m_labelIsNanError = false;
  std::string m_error;
};

/// Whitespace-separated words of a header line.
std::vector<std::string> splitWords(std::string_view line);
/// A non-negative decimal integer, the whole word.
bool parseSize(const std::string& word, std::size_t& out);

/// One line per point: "x y z r g b label [score]", or "x y z rgb label [score]" with the colour
/// packed into one integer (PCD). Floats with 9 significant digits, so they read back exactly.
void writeAsciiPoints(std::ostream& out, const LabeledCloud& cloud, bool withScores,
                      bool packedColour, const std::vector<WriteOptions::ExtraField>& extras);

/// Human-readable count with thousands separators: 2,000,000.
std::string withCommas(std::size_t n);

// Format back ends. `data`/`size` is the whole file.
Result<LoadedCloud> readPly(const std::string& path, const char* data, std::size_t size,
                            const ReadOptions& options, Progress* progress);
Result<LoadedCloud> readPcd(const std::string& path, const char* data, std::size_t size,
                            const ReadOptions& options, Progress* progress);
Result<LoadedCloud> readText(const std::string& path, const char* data, std::size_t size,
                             const ReadOptions& options, Progress* progress);

/// True when the bytes start like a file of that format.
bool looksLikePly(const char* data, std::size_t size);
bool looksLikePcd(const char* data, std::size_t size);

Status writePly(const std::string& path, const LabeledCloud& cloud, const WriteOptions& options);
Status writePcd(const std::string& path, const LabeledCloud& cloud, const WriteOptions& options);
Status writeText(const std::string& path, const LabeledCloud& cloud, const WriteOptions& options);

}  // namespace peduncle::core::detail
