#include "LabelPatch.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "MappedFile.h"
#include "peduncle/core/io/LabelsInPlace.h"

namespace peduncle::core::detail {

namespace {

template <typename T>
void storeAs(char* p, T value, bool swap) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (swap)
    std::reverse(bytes, bytes + sizeof(T));
  std::memcpy(p, bytes, sizeof(T));
}

}  // namespace

bool fitsScalar(ScalarType type, uint32_t label) {
  switch (type) {
    case ScalarType::Int8:
      return label <= 127u;
    case ScalarType::UInt8:
      return label <= 255u;
    case ScalarType::Int16:
      return label <= 32767u;
    case ScalarType::UInt16:
      return label <= 65535u;
    case ScalarType::Int32:
      return label <= 2147483647u;
    case ScalarType::Float32:
      return label <= (1u << 24);  // every integer up to 2^24 is a float exactly
    case ScalarType::UInt32:
    case ScalarType::Int64:
    case ScalarType::UInt64:
    case ScalarType::Float64:
      return true;
  }
  return false;
}

const char* scalarTypeName(ScalarType type) {
  switch (type) {
    case ScalarType::Int8:
      return "char";
    case ScalarType::UInt8:
      return "uchar";
    case ScalarType::Int16:
      return "short";
    case ScalarType::UInt16:
      return "ushort";
    case ScalarType::Int32:
      return "int";
    case ScalarType::UInt32:
      return "uint";
    case ScalarType::Int64:
      return "int64";
    case ScalarType::UInt64:
      return "uint64";
    case ScalarType::Float32:
      return "float";
    case ScalarType::Float64:
      return "double";
  }
  return "?";
}

void writeLabelScalar(char* p, ScalarType type, uint32_t label, bool swap) {
  switch (type) {
    case ScalarType::Int8:
      storeAs(p, static_cast<int8_t>(label), swap);
      break;
    case ScalarType::UInt8:
      storeAs(p, static_cast<uint8_t>(label), swap);
      break;
    case ScalarType::Int16:
      storeAs(p, static_cast<int16_t>(label), swap);
      break;
    case ScalarType::UInt16:
      storeAs(p, static_cast<uint16_t>(label), swap);
      break;
    case ScalarType::Int32:
      storeAs(p, static_cast<int32_t>(label), swap);
      break;
    case ScalarType::UInt32:
      storeAs(p, label, swap);
      break;
    case ScalarType::Int64:
      storeAs(p, static_cast<int64_t>(label), swap);
      break;
    case ScalarType::UInt64:
      storeAs(p, static_cast<uint64_t>(label), swap);
      break;
    case ScalarType::Float32:
      storeAs(p, static_cast<float>(label), swap);
      break;
    case ScalarType::Float64:
      storeAs(p, static_cast<double>(label), swap);
      break;
  }
}

std::string labelToken(uint32_t label, std::string_view old) {
  double was = 0;
  if (parseNumber(old.data(), old.data() + old.size(), was) && was == double(label))
    return std::string(old);
  std::string text = std::to_string(label);
  const std::size_t dot = old.find('.');
  if (dot != std::string_view::npos) {
    std::size_t decimals = 0;
    while (dot + 1 + decimals < old.size() &&
           std::isdigit(static_cast<unsigned char>(old[dot + 1 + decimals])))
      ++decimals;
    // "2." stays "3.", "2.000000" becomes "3.000000": the file's own style.
    text += "." + std::string(decimals, '0');
  }
  return text;
}

bool LabelFeed::next(double x, double y, double z, bool& keep, uint32_t& label) {
  ++m_row;
  float fx = static_cast<float>(x), fy = static_cast<float>(y), fz = static_cast<float>(z);
  keep = !std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(fz);
  if (m_scale != 1.0f) {  // as readCloud scaled them: the float, times the float scale
    fx *= m_scale;
    fy *= m_scale;
    fz *= m_scale;
  }
  if (keep) {
    ++m_keptAsIs;
    return true;
  }
  if (m_next >= m_cloud.size()) {
    m_error = Error{m_path,
                    "the file holds more points than the open cloud (" +
                        withCommas(m_cloud.size()) + "): it changed since it was read",
                    ErrorKind::Invalid};
    return false;
  }
  const Eigen::Vector3f& p = m_cloud.positions()[m_next];
  if (p.x() != fx || p.y() != fy || p.z() != fz) {
    m_error = Error{m_path,
                    "point " + withCommas(m_row) +
                        " of the file is not where the open cloud has it: the file changed "
                        "since it was read",
                    ErrorKind::Invalid};
    return false;
  }
  label = m_cloud.labels()[m_next++];
  return true;
}

Status LabelFeed::finish() const {
  if (!m_error.reason.empty())
    return m_error;
  if (m_next != m_cloud.size())
    return Error{m_path,
                 "the file holds " + withCommas(m_next) +
                     " points with finite coordinates, the "
                     "open cloud " +
                     withCommas(m_cloud.size()) + ": it changed since it was read",
                 ErrorKind::Invalid};
  return {};
}

std::string labelsFit(const LabeledCloud& cloud, ScalarType type, const std::string& field) {
  uint32_t worst = 0;
  bool bad = false;
  for (uint32_t l : cloud.labels())
    if (!fitsScalar(type, l) && (!bad || l > worst)) {
      worst = l;
      bad = true;
    }
  if (!bad)
    return {};
  return "the file's label field '" + field + "' is " + scalarTypeName(type) +
         " and cannot hold label " + std::to_string(worst);
}

}  // namespace peduncle::core::detail

namespace peduncle::core {

Status writeLabelsInPlace(const std::string& path, const LabeledCloud& cloud, double scale) {
  if (!validInputScale(scale))
    return Error{path,
                 "scale " + std::to_string(scale) + " is not a factor above 0 and at most 1e6",
                 ErrorKind::Invalid};
  const auto s = static_cast<float>(scale);
  detail::MappedFile file;
  if (std::string reason = file.open(path); !reason.empty())
    return Error{path, reason, ErrorKind::Io};
  const char* data = file.data();
  const std::size_t size = file.size();
  try {
    if (detail::looksLikePly(data, size))
      return detail::patchPlyLabels(path, data, size, cloud, s);
    if (detail::looksLikePcd(data, size))
      return detail::patchPcdLabels(path, data, size, cloud, s);
    if (formatFromExtension(path) == CloudFormat::Text)
      return detail::patchTextLabels(path, data, size, cloud, s);
  } catch (const std::bad_alloc&) {
    return Error{path, "not enough memory to rewrite the labels", ErrorKind::Internal};
  }
  return Error{path,
               "only PLY, PCD and text (.xyz .txt .pts .asc) files hold labels that can be "
               "written back in place",
               ErrorKind::Unsupported};
}

}  // namespace peduncle::core
