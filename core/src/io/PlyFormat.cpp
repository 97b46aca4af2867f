// PLY reading and writing: ascii, binary_little_endian and binary_big_endian.

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <limits>
#include <sstream>

#include "FormatCommon.h"
#include "LabelPatch.h"
#include "peduncle/core/base/AtomicFile.h"

namespace peduncle::core::detail {

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;

struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::Float32;
  bool isList = false;
  ScalarType countType = ScalarType::UInt8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;

  bool hasList() const {
    return std::any_of(properties.begin(), properties.end(),
                       [](const auto& p) { return p.isList; });
  }
  std::size_t fixedStride() const {
    std::size_t s = 0;
    for (const auto& p : properties)
      s += scalarSize(p.type);
    return s;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& p : properties)
      n.push_back(p.name);
    return n;
  }
};

enum class PlyEncoding { Ascii, BinaryLittle, BinaryBig };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  bool posePresent = false;  ///< our writer's comment: the identity camera is a pose
  std::vector<PlyElement> elements;
  std::size_t bodyOffset = 0;
};

bool parseType(const std::string& word, ScalarType& type) {
  static const std::map<std::string, ScalarType> types = {
      {"char", ScalarType::Int8},      {"int8", ScalarType::Int8},
      {"uchar", ScalarType::UInt8},    {"uint8", ScalarType::UInt8},
      {"short", ScalarType::Int16},    {"int16", ScalarType::Int16},
      {"ushort", ScalarType::UInt16},  {"uint16", ScalarType::UInt16},
      {"int", ScalarType::Int32},      {"int32", ScalarType::Int32},
      {"uint", ScalarType::UInt32},    {"uint32", ScalarType::UInt32},
      {"float", ScalarType::Float32},  {"float32", ScalarType::Float32},
      {"double", ScalarType::Float64}, {"float64", ScalarType::Float64}};
  auto it = types.find(word);
  if (it == types.end())
    return false;
  type = it->second;
  return true;
}

/// Parses the header; returns an empty string or the reason it is not a valid PLY header.
std::string parseHeader(const char* data, std::size_t size, PlyHeader& header) {
  std::size_t pos = 0;
  int lineNo = 0;
  bool sawFormat = false;
  const std::size_t limit = std::min(size, kMaxHeaderBytes);
  // Past the 1 MiB limit it is not a header we read, whether or not a line ends at the limit.
  const char* noEnd = size > kMaxHeaderBytes
                          ? "PLY header has no end_header within the first 1 MiB"
                          : "PLY header ends before end_header (file is truncated)";
  while (true) {
    if (pos >= limit)
      return noEnd;
    const char* nl = static_cast<const char*>(std::memchr(data + pos, '\n', limit - pos));
    if (!nl)
      return noEnd;
    std::string_view line(data + pos, static_cast<std::size_t>(nl - (data + pos)));
    pos = static_cast<std::size_t>(nl - data) + 1;
    ++lineNo;
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    if (lineNo == 1) {
      if (line != "ply")
        return "not a PLY file (the first line is not 'ply')";
      continue;
    }
    if (line.find('\0') != std::string_view::npos)
      return "PLY header line " + std::to_string(lineNo) + " holds binary data";
    const auto words = splitWords(line);
    if (words.empty())
      continue;
    const std::string& key = words[0];
    const std::string where = " (header line " + std::to_string(lineNo) + ")";
    if (key == "comment" || key == "obj_info") {
      if (key == "comment" && line.substr(std::min(line.size(), std::size_t(8))) ==
                                  std::string_view(kPosePresentComment))
        header.posePresent = true;
      continue;
    }
    if (key == "format") {
      if (words.size() < 3)
        return "malformed format line" + where;
      if (words[1] == "ascii")
        header.encoding = PlyEncoding::Ascii;
      else if (words[1] == "binary_little_endian")
        header.encoding = PlyEncoding::BinaryLittle;
      else if (words[1] == "binary_big_endian")
        header.encoding = PlyEncoding::BinaryBig;
      else
        return "unknown PLY format '" + words[1] + "'" + where;
      sawFormat = true;
    } else if (key == "element") {
      PlyElement e;
      if (words.size() != 3 || !parseSize(words[2], e.count))
        return "malformed element line '" + std::string(line) + "'" + where;
      e.name = words[1];
      header.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (header.elements.empty())
        return "property before any element" + where;
      PlyProperty p;
      if (words.size() == 5 && words[1] == "list") {
        p.isList = true;
        if (!parseType(words[2], p.countType) || !parseType(words[3], p.type) ||
            isFloating(p.countType))
          return "unknown list property types in '" + std::string(line) + "'" + where;
        p.name = words[4];
      } else if (words.size() == 3) {
        if (!parseType(words[1], p.type))
          return "unknown property type '" + words[1] + "'" + where;
        p.name = words[2];
      } else {
        return "malformed property line '" + std::string(line) + "'" + where;
      }
      if (header.elements.back().properties.size() >= kMaxValuesPerPoint)
        return "element '" + header.elements.back().name.substr(0, 24) + "' has more than " +
               std::to_string(kMaxValuesPerPoint) + " properties" + where;
      header.elements.back().properties.push_back(std::move(p));
    } else if (key == "end_header") {
      if (!sawFormat)
        return "PLY header has no format line";
      header.bodyOffset = pos;
      return {};
    } else {
      return "unknown PLY header keyword '" + key + "'" + where;
    }
  }
}

/// Walks an ascii body token by token, counting lines for messages.
class AsciiCursor {
 public:
  AsciiCursor(const char* begin, const char* end, int firstLine)
      : m_pos(begin), m_end(end), m_line(firstLine) {}

  /// Next token as a number; false at the end of the data or on a non-number (reason set).
  bool next(double& value, std::string& reason) {
    while (m_pos < m_end && std::isspace(static_cast<unsigned char>(*m_pos))) {
      if (*m_pos == '\n')
        ++m_line;
      ++m_pos;
    }
    if (m_pos >= m_end) {
      m_ended = true;
      reason = "end of data";
      return false;
    }
    const char* start = m_pos;
    while (m_pos < m_end && !std::isspace(static_cast<unsigned char>(*m_pos)))
      ++m_pos;
    if (!parseNumber(start, m_pos, value)) {
      std::string token(start, std::min<std::size_t>(static_cast<std::size_t>(m_pos - start), 24));
      for (char& c : token)
        if (!std::isprint(static_cast<unsigned char>(c)))
          c = '?';
      reason = "body line " + std::to_string(m_line) + ": '" + token + "' is not a number";
      return false;
    }
    return true;
  }
  int line() const { return m_line; }
  /// True once next() failed because the data ended (not because of a bad token).
  bool ended() const { return m_ended; }

 private:
  const char* m_pos;
  const char* m_end;
  int m_line;
  bool m_ended = false;
};

/// Reads one row of an element into `values` (one entry per non-list property; list
/// properties are skipped). Binary variant: advances `pos`, false when the data ends.
bool readBinaryRow(const PlyElement& e, const char* data, std::size_t size, std::size_t& pos,
                   bool swap, std::vector<double>& values, std::string* reason = nullptr) {
  values.clear();
  for (const auto& p : e.properties) {
    if (p.isList) {
      const std::size_t cs = scalarSize(p.countType);
      if (pos + cs > size)
        return false;
      const double n = readScalar(data + pos, p.countType, swap);
      pos += cs;
      if (n < 0 || n > double(kMaxListLength)) {
        if (reason)
          *reason = "list property '" + p.name.substr(0, 24) + "' of " + e.name.substr(0, 24) +
                    " has length " + std::to_string(static_cast<long long>(n)) +
                    (n < 0 ? "" : ", more than " + std::to_string(kMaxListLength));
        return false;
      }
      const std::size_t bytes = static_cast<std::size_t>(n) * scalarSize(p.type);
      if (bytes > size - pos)
        return false;
      pos += bytes;
      values.push_back(0.0);
    } else {
      const std::size_t s = scalarSize(p.type);
      if (pos + s > size)
        return false;
      values.push_back(readScalar(data + pos, p.type, swap));
      pos += s;
    }
  }
  return true;
}

bool readAsciiRow(const PlyElement& e, AsciiCursor& cursor, std::vector<double>& values,
                  std::string& reason) {
  values.clear();
  double v = 0;
  for (const auto& p : e.properties) {
    if (!cursor.next(v, reason))
      return false;
    if (p.isList) {
      if (v < 0 || v != std::floor(v) || v > double(kMaxListLength)) {
        reason = "body line " + std::to_string(cursor.line()) + ": bad list length";
        if (v > double(kMaxListLength))
          reason += " (more than " + std::to_string(kMaxListLength) + ")";
        return false;
      }
      for (std::size_t k = 0, n = static_cast<std::size_t>(v); k < n; ++k)
        if (!cursor.next(v, reason))
          return false;
      values.push_back(0.0);
    } else {
      values.push_back(v);
    }
  }
  return true;
}

/// Which vertex properties carry what we keep.
struct VertexLayout {
  int x = -1, y = -1, z = -1;
  int red = -1, green = -1, blue = -1;
  int packed = -1;
  int label = -1;
  int score = -1;
  bool colourUnitRange = false;
};

std::string resolveLayout(const PlyElement& vertex, VertexLayout& layout) {
  const auto names = vertex.names();
  auto find = [&](std::initializer_list<const char*> c) {
    return findField(names, std::vector<std::string>(c.begin(), c.end()));
  };
  layout.x = find({"x"});
  layout.y = find({"y"});
  layout.z = find({"z"});
  if (layout.x < 0 || layout.y < 0 || layout.z < 0)
    return "the vertex element has no x, y and z properties";
  layout.red = find({"red", "r", "diffuse_red"});
  layout.green = find({"green", "g", "diffuse_green"});
  layout.blue = find({"blue", "b", "diffuse_blue"});
  if (layout.red < 0 || layout.green < 0 || layout.blue < 0) {
    layout.red = layout.green = layout.blue = -1;
    layout.packed = find({"rgb", "rgba"});
    if (layout.packed >= 0 && scalarSize(vertex.properties[layout.packed].type) != 4)
      return "packed colour property '" + names[layout.packed] + "' is not 4 bytes";
  } else {
    layout.colourUnitRange = isFloating(vertex.properties[layout.red].type);
  }
  layout.label = findField(names, labelFieldNames());
  layout.score = findField(names, scoreFieldNames());
  for (int idx : {layout.x, layout.y, layout.z, layout.red, layout.green, layout.blue,
                  layout.packed, layout.label, layout.score})
    if (idx >= 0 && vertex.properties[idx].isList)
      return "vertex property '" + names[idx] + "' is a list";
  return {};
}

SensorPose poseFromCamera(const PlyElement& camera, const std::vector<double>& row,
                          bool markedPresent) {
  const auto names = camera.names();
  auto get = [&](const char* n, double fallback) {
    int i = findField(names, {n});
    return i >= 0 ? row[i] : fallback;
  };
  SensorPose pose;
  pose.origin =
      Eigen::Vector3f(static_cast<float>(get("view_px", 0)), static_cast<float>(get("view_py", 0)),
                      static_cast<float>(get("view_pz", 0)));
  Eigen::Matrix3f r;
  const char* axes[3][3] = {{"x_axisx", "x_axisy", "x_axisz"},
                            {"y_axisx", "y_axisy", "y_axisz"},
                            {"z_axisx", "z_axisy", "z_axisz"}};
  // PCL's convention: the "x axis" triple is the first row of the rotation matrix.
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c)
      r(a, c) = static_cast<float>(get(axes[a][c], a == c ? 1 : 0));
  // Re-orthonormalise: files store a few decimals only.
  Eigen::Quaternionf q(r);
  if (!q.coeffs().allFinite() || q.norm() < 1e-6f)
    q = Eigen::Quaternionf::Identity();
  pose.orientation = q.normalized();
  // PCL's writer adds a camera element to every PLY, the identity when it knows no pose: only
  // a camera other than the identity is a pose, or one our writer marked present.
  pose.present = markedPresent || !pose.isIdentity();
  return pose;
}

/// Ascii rows the body cannot hold, refused before any is read (a value needs at least a byte,
/// an empty row its line end): the reason, or empty. This also ends the loop over a huge count
/// of property-less rows; binary rows are checked against the bytes left as they are read.
std::string asciiRowsBeyondBody(const PlyHeader& header, std::size_t bodySize) {
  for (const PlyElement& e : header.elements) {
    std::size_t claimed = 0;
    if (!checkedMul(e.count, std::max<std::size_t>(1, e.properties.size()), claimed) ||
        claimed > bodySize)
      return "the header declares " + withCommas(e.count) + " " + e.name.substr(0, 24) +
             " rows, more than the " + withCommas(bodySize) + " bytes of its body can hold";
  }
  return {};
}

}  // namespace

bool looksLikePly(const char* data, std::size_t size) {
  return size >= 4 && std::memcmp(data, "ply", 3) == 0 && (data[3] == '\n' || data[3] == '\r');
}

Result<LoadedCloud> readPly(const std::string& path, const char* data, std::size_t size,
                            const ReadOptions& options, Progress* progress) {
  PlyHeader header;
  if (std::string reason = parseHeader(data, size, header); !reason.empty())
    return Error{path, reason, ErrorKind::Format};

  int vertexIndex = -1, cameraIndex = -1;
  for (std::size_t i = 0; i < header.elements.size(); ++i) {
    if (header.elements[i].name == "vertex" && vertexIndex < 0)
      vertexIndex = static_cast<int>(i);
    if (header.elements[i].name == "camera" && cameraIndex < 0)
      cameraIndex = static_cast<int>(i);
  }
  if (vertexIndex < 0)
    return Error{path, "the PLY header declares no vertex element", ErrorKind::Format};
  const PlyElement& vertex = header.elements[vertexIndex];
  VertexLayout layout;
  if (std::string reason = resolveLayout(vertex, layout); !reason.empty())
    return Error{path, reason, ErrorKind::Format};

  const bool binary = header.encoding != PlyEncoding::Ascii;
  const bool swap = header.encoding == PlyEncoding::BinaryBig;
  const std::size_t bodySize = size - header.bodyOffset;
  const char* body = data + header.bodyOffset;

  // Never reserve more than the body could hold: a lying header must not exhaust memory.
  const std::size_t minRowBytes =
      binary ? std::max<std::size_t>(1, vertex.fixedStride()) : 2 * vertex.properties.size();
  const std::size_t expected =
      std::min(vertex.count, bodySize / std::max<std::size_t>(1, minRowBytes));
  CloudBuilder builder(path, options, expected, layout.score >= 0);
  CloudFileInfo& info = builder.info();
  info.format = CloudFormat::Ply;
  info.encoding = binary ? (swap ? "binary_big_endian" : "binary_little_endian") : "ascii";
  info.fields = vertex.names();
  for (std::size_t i = 0; i < header.elements.size(); ++i)
    if (static_cast<int>(i) != vertexIndex && static_cast<int>(i) != cameraIndex)
      info.otherElements.push_back(header.elements[i].name);
  info.pointsInFile = vertex.count;
  info.width = vertex.count;
  info.hasColour = layout.red >= 0 || layout.packed >= 0;
  info.hasScores = layout.score >= 0;
  if (layout.label >= 0) {
    info.labelField = vertex.properties[layout.label].name;
    builder.requireLabels();
  }

  // Every element is read (or, binary without lists, skipped by its stride) and checked, the
  // ones after the vertices too: a file whose faces lie is refused, not half read.
  const std::size_t lastNeeded = header.elements.size() - 1;
  if (!binary)
    if (std::string reason = asciiRowsBeyondBody(header, bodySize); !reason.empty())
      return Error{path, reason, ErrorKind::Format};
  std::vector<double> row;
  std::size_t pos = 0;
  AsciiCursor cursor(body, body + bodySize, 1);  // body lines count from 1, as in PCD
  std::string reason;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t progressStep = 1 << 18;

  auto addRow = [&](const std::vector<double>& v) {
    Rgb colour{255, 255, 255};
    if (layout.red >= 0) {
      colour = {channelFromValue(v[layout.red], layout.colourUnitRange),
                channelFromValue(v[layout.green], layout.colourUnitRange),
                channelFromValue(v[layout.blue], layout.colourUnitRange)};
    }
    return builder.add(static_cast<float>(v[layout.x]), static_cast<float>(v[layout.y]),
                       static_cast<float>(v[layout.z]), colour,
                       layout.label >= 0 ? v[layout.label] : nan,
                       layout.score >= 0 ? static_cast<float>(v[layout.score]) : 0.0f);
  };

  for (std::size_t ei = 0; ei <= lastNeeded; ++ei) {
    const PlyElement& e = header.elements[ei];
    const bool isVertex = static_cast<int>(ei) == vertexIndex;
    const bool isCamera = static_cast<int>(ei) == cameraIndex;
    if (binary && !e.hasList()) {
      const std::size_t stride = e.fixedStride();
      if (stride && e.count > (bodySize - pos) / stride) {
        return Error{path,
                     "truncated binary body: the header declares " + withCommas(e.count) + " " +
                         e.name + " rows of " + std::to_string(stride) + " bytes (" +
                         withCommas(e.count * stride) + " bytes) but only " +
                         withCommas(bodySize - pos) + " bytes remain",
                     ErrorKind::Format};
      }
      if (isVertex) {
        // Fast path: precomputed offsets into fixed-size rows.
        std::vector<std::size_t> offsets;
        std::size_t off = 0;
        for (const auto& p : e.properties) {
          offsets.push_back(off);
          off += scalarSize(p.type);
        }
        auto get = [&](const char* rowPtr, int idx) {
          return readScalar(rowPtr + offsets[idx], e.properties[idx].type, swap);
        };
        const bool fastXyz = !swap && e.properties[layout.x].type == ScalarType::Float32 &&
                             e.properties[layout.y].type == ScalarType::Float32 &&
                             e.properties[layout.z].type == ScalarType::Float32;
        const bool ucharColour = layout.red >= 0 &&
                                 e.properties[layout.red].type == ScalarType::UInt8 &&
                                 e.properties[layout.green].type == ScalarType::UInt8 &&
                                 e.properties[layout.blue].type == ScalarType::UInt8;
        for (std::size_t i = 0; i < e.count; ++i) {
          const char* r = body + pos + i * stride;
          float x, y, z;
          if (fastXyz) {
            std::memcpy(&x, r + offsets[layout.x], 4);
            std::memcpy(&y, r + offsets[layout.y], 4);
            std::memcpy(&z, r + offsets[layout.z], 4);
          } else {
            x = static_cast<float>(get(r, layout.x));
            y = static_cast<float>(get(r, layout.y));
            z = static_cast<float>(get(r, layout.z));
          }
          Rgb colour{255, 255, 255};
          if (ucharColour) {
            colour = {static_cast<uint8_t>(r[offsets[layout.red]]),
                      static_cast<uint8_t>(r[offsets[layout.green]]),
                      static_cast<uint8_t>(r[offsets[layout.blue]])};
          } else if (layout.red >= 0) {
            colour = {channelFromValue(get(r, layout.red), layout.colourUnitRange),
                      channelFromValue(get(r, layout.green), layout.colourUnitRange),
                      channelFromValue(get(r, layout.blue), layout.colourUnitRange)};
          } else if (layout.packed >= 0) {
            colour = unpackRgb(readBits32(r + offsets[layout.packed], swap));
          }
          const double label = layout.label >= 0 ? get(r, layout.label) : nan;
          const float score = layout.score >= 0 ? static_cast<float>(get(r, layout.score)) : 0.0f;
          if (!builder.add(x, y, z, colour, label, score))
            return Error{path, builder.error(), ErrorKind::Format};
          if ((i + 1) % progressStep == 0) {
            if (isCancelled(progress))
              return Error::cancelled(path);
            reportProgress(progress, double(i + 1) / double(e.count), "Reading " + path);
          }
        }
      } else if (isCamera && e.count > 0) {
        std::size_t p = pos;
        readBinaryRow(e, body, bodySize, p, swap, row);
        builder.cloud().setSensorPose(poseFromCamera(e, row, header.posePresent));
        info.hasSensorPose = builder.cloud().sensorPose().present;
      }
      pos += e.count * stride;
      continue;
    }
    for (std::size_t i = 0; i < e.count; ++i) {
      bool ok;
      if (binary) {
        reason.clear();
        ok = readBinaryRow(e, body, bodySize, pos, swap, row, &reason);
        if (!ok && reason.empty())
          reason = "truncated binary body: the data ends inside " + e.name + " row " +
                   withCommas(i) + " of " + withCommas(e.count);
      } else {
        ok = readAsciiRow(e, cursor, row, reason);
        if (!ok && cursor.ended())
          reason = "the header declares " + withCommas(e.count) + " " + e.name +
                   " rows but the body ends after " + withCommas(i);
      }
      if (!ok)
        return Error{path, reason, ErrorKind::Format};
      if (isVertex) {
        // Packed colour in ascii: the integer value holds the bits (or a float's bits).
        if (layout.packed >= 0 && !binary) {
          const double v = row[layout.packed];
          uint32_t bits;
          if (isFloating(e.properties[layout.packed].type)) {
            float f = static_cast<float>(v);
            std::memcpy(&bits, &f, 4);
          } else {
            bits = v >= 0 && v <= 4294967295.0 ? static_cast<uint32_t>(v) : 0u;
          }
          if (!builder.add(static_cast<float>(row[layout.x]), static_cast<float>(row[layout.y]),
                           static_cast<float>(row[layout.z]), unpackRgb(bits),
                           layout.label >= 0 ? row[layout.label] : nan,
                           layout.score >= 0 ? static_cast<float>(row[layout.score]) : 0.0f))
            return Error{path, builder.error(), ErrorKind::Format};
        } else if (!addRow(row)) {
          return Error{path, builder.error(), ErrorKind::Format};
        }
        if ((i + 1) % progressStep == 0) {
          if (isCancelled(progress))
            return Error::cancelled(path);
          reportProgress(progress, double(i + 1) / double(e.count), "Reading " + path);
        }
      } else if (isCamera && i == 0) {
        builder.cloud().setSensorPose(poseFromCamera(e, row, header.posePresent));
        info.hasSensorPose = builder.cloud().sensorPose().present;
      }
    }
  }
  reportProgress(progress, 1.0, "Read " + path);
  return builder.finish();
}

Status writePly(const std::string& path, const LabeledCloud& cloud, const WriteOptions& options) {
  const bool withScores = options.writeScores && cloud.hasScores();
  // A pose that is there stays there, the identity (a sensor's own frame) included.
  const bool withCamera = cloud.sensorPose().known();
  std::ostringstream header;
  header << "ply\n"
         << "format " << (options.ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
         << "comment written by Peduncle Studio\n";
  if (withCamera && cloud.sensorPose().isIdentity())
    header << "comment " << kPosePresentComment << "\n";
  header << "element vertex " << cloud.size() << "\n"
         << "property float x\nproperty float y\nproperty float z\n"
         << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
         << "property uint label\n";
  if (withScores)
    header << "property float score\n";
  for (const auto& extra : options.extraFields)
    header << "property uint " << extra.name << "\n";
  // The camera element as PCL's PLY writer lays it out (PCL's reader expects every property).
  static const char* kCameraFloats[] = {"view_px", "view_py", "view_pz", "x_axisx", "x_axisy",
                                        "x_axisz", "y_axisx", "y_axisy", "y_axisz", "z_axisx",
                                        "z_axisy", "z_axisz", "focal",   "scalex",  "scaley",
                                        "centerx", "centery"};
  if (withCamera) {
    header << "element camera 1\n";
    for (const char* p : kCameraFloats)
      header << "property float " << p << "\n";
    header << "property int viewportx\nproperty int viewporty\n"
           << "property float k1\nproperty float k2\n";
  }
  header << "end_header\n";
  std::array<float, 17> camera{};
  const std::array<int32_t, 2> viewport{static_cast<int32_t>(cloud.size()), 1};
  if (withCamera) {
    const auto& pose = cloud.sensorPose();
    const Eigen::Matrix3f r = pose.orientation.toRotationMatrix();
    // Rows of the rotation matrix as x/y/z axes, as PCL's PLY writer stores them.
    camera = {pose.origin.x(), pose.origin.y(), pose.origin.z(), r(0, 0), r(0, 1), r(0, 2),
              r(1, 0),         r(1, 1),         r(1, 2),         r(2, 0), r(2, 1), r(2, 2)};
  }

  return writeFileAtomically(path, [&](std::ostream& out) -> std::string {
    out << header.str();
    const auto& pos = cloud.positions();
    const auto& col = cloud.colours();
    const auto& lab = cloud.labels();
    if (options.ascii) {
      writeAsciiPoints(out, cloud, withScores, false, options.extraFields);
      if (withCamera) {
        out.precision(9);
        for (float v : camera)
          out << v << " ";
        out << viewport[0] << " " << viewport[1] << " 0 0\n";
      }
    } else {
      const std::size_t scalars = 19 + (withScores ? 4 : 0);
      const std::size_t stride = scalars + 4 * options.extraFields.size();
      std::vector<char> buffer;
      const std::size_t chunk = 1 << 16;
      buffer.resize(chunk * stride);
      for (std::size_t start = 0; start < cloud.size(); start += chunk) {
        const std::size_t n = std::min(chunk, cloud.size() - start);
        char* p = buffer.data();
        for (std::size_t i = start; i < start + n; ++i) {
          std::memcpy(p, pos[i].data(), 12);
          std::memcpy(p + 12, col[i].data(), 3);
          std::memcpy(p + 15, &lab[i], 4);
          if (withScores)
            std::memcpy(p + 19, &cloud.scores()[i], 4);
          for (std::size_t e = 0; e < options.extraFields.size(); ++e)
            std::memcpy(p + scalars + 4 * e, &(*options.extraFields[e].values)[i], 4);
          p += stride;
        }
        out.write(buffer.data(), static_cast<std::streamsize>(n * stride));
      }
      if (withCamera) {
        const float distortion[2] = {0.0f, 0.0f};
        out.write(reinterpret_cast<const char*>(camera.data()), sizeof(camera));
        out.write(reinterpret_cast<const char*>(viewport.data()), sizeof(viewport));
        out.write(reinterpret_cast<const char*>(distortion), sizeof(distortion));
      }
    }
    return {};
  });
}

namespace {

/// Byte offsets (from the start of the body) of each property of the binary row at `pos`,
/// which advances past the row; false when the data end inside it or a list lies about its length.
bool binaryRowOffsets(const PlyElement& e, const char* body, std::size_t bodySize, std::size_t& pos,
                      bool swap, std::vector<std::size_t>& offsets) {
  offsets.clear();
  for (const auto& p : e.properties) {
    offsets.push_back(pos);
    if (p.isList) {
      const std::size_t cs = scalarSize(p.countType);
      if (cs > bodySize - pos)
        return false;
      const double n = readScalar(body + pos, p.countType, swap);
      pos += cs;
      if (n < 0 || n > double(kMaxListLength))
        return false;
      const std::size_t bytes = static_cast<std::size_t>(n) * scalarSize(p.type);
      if (bytes > bodySize - pos)
        return false;
      pos += bytes;
    } else {
      const std::size_t s = scalarSize(p.type);
      if (s > bodySize - pos)
        return false;
      pos += s;
    }
  }
  return true;
}

/// The tokens of one ascii row, one per non-list property (empty for lists); false at the end
/// of the data or on a bad list length.
bool asciiRowTokens(const PlyElement& e, TokenCursor& cursor, std::vector<std::string_view>& out) {
  out.clear();
  std::string_view t;
  for (const auto& p : e.properties) {
    if (!cursor.next(t))
      return false;
    if (p.isList) {
      double n = 0;
      if (!parseNumber(t.data(), t.data() + t.size(), n) || n < 0 || n != std::floor(n) ||
          n > double(kMaxListLength))
        return false;
      for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k)
        if (!cursor.next(t))
          return false;
      out.emplace_back();
    } else {
      out.push_back(t);
    }
  }
  return true;
}

/// Why rewriting the file with our writer (to add a label field) would lose something, or "".
std::string plyRewriteLoss(const PlyHeader& header, std::size_t vertexIndex) {
  if (header.elements.size() != 1)
    return "would lose the file's '" +
           header.elements[vertexIndex == 0 ? 1 : 0].name.substr(0, 24) + "' element";
  if (header.encoding == PlyEncoding::BinaryBig)
    return "would turn it little endian";
  for (const auto& p : header.elements[vertexIndex].properties) {
    const bool isFloat = !p.isList && p.type == ScalarType::Float32;
    const bool isByte = !p.isList && p.type == ScalarType::UInt8;
    const bool ok =
        ((p.name == "x" || p.name == "y" || p.name == "z" || p.name == "score") && isFloat) ||
        ((p.name == "red" || p.name == "green" || p.name == "blue") && isByte);
    if (!ok)
      return "would lose the field '" + p.name.substr(0, 24) + "' (" +
             (p.isList ? std::string("list") : std::string(scalarTypeName(p.type))) + ")";
  }
  return {};
}

/// The whole file written again by our writer, which adds `label` (plyRewriteLoss said nothing
/// is lost: every point is kept, same encoding).
Status rewriteWithLabels(const std::string& path, const LabeledCloud& cloud,
                         const PlyHeader& header, const PlyElement& vertex) {
  WriteOptions options;
  options.format = CloudFormat::Ply;
  options.ascii = header.encoding == PlyEncoding::Ascii;
  const auto names = vertex.names();
  options.writeScores = findField(names, {"score"}) >= 0;
  return writePly(path, cloud, options);
}

double tokenValue(std::string_view t) {
  double v = std::numeric_limits<double>::quiet_NaN();
  parseNumber(t.data(), t.data() + t.size(), v);
  return v;
}

}  // namespace

Status patchPlyLabels(const std::string& path, const char* data, std::size_t size,
                      const LabeledCloud& cloud, float scale) {
  PlyHeader header;
  if (std::string reason = parseHeader(data, size, header); !reason.empty())
    return Error{path, reason, ErrorKind::Format};
  std::size_t vi = header.elements.size();
  for (std::size_t i = 0; i < header.elements.size() && vi == header.elements.size(); ++i)
    if (header.elements[i].name == "vertex")
      vi = i;
  if (vi == header.elements.size())
    return Error{path, "the PLY header declares no vertex element", ErrorKind::Format};
  const PlyElement& vertex = header.elements[vi];
  const auto names = vertex.names();
  const int ix = findField(names, {"x"}), iy = findField(names, {"y"}),
            iz = findField(names, {"z"});
  const int il = findField(names, labelFieldNames());
  if (ix < 0 || iy < 0 || iz < 0)
    return Error{path, "the vertex element has no x, y and z properties", ErrorKind::Format};
  // Without a label field the file is rewritten by our writer, which adds one: only when it
  // holds nothing that writer would not reproduce exactly.
  const bool addField = il < 0;
  if (addField) {
    if (std::string reason = plyRewriteLoss(header, vi); !reason.empty())
      return Error{path, "the file has no label field, and adding one " + reason,
                   ErrorKind::Unsupported};
  }
  if (vertex.properties[ix].isList || vertex.properties[iy].isList || vertex.properties[iz].isList)
    return Error{path, "a coordinate is a list property", ErrorKind::Unsupported};
  const PlyProperty lp = addField ? PlyProperty{} : vertex.properties[static_cast<std::size_t>(il)];
  if (lp.isList)
    return Error{path, "the label field '" + lp.name + "' is a list", ErrorKind::Unsupported};
  if (std::string reason = labelsFit(cloud, lp.type, lp.name); !addField && !reason.empty())
    return Error{path, reason, ErrorKind::Unsupported};

  const bool binary = header.encoding != PlyEncoding::Ascii;
  const bool swap = header.encoding == PlyEncoding::BinaryBig;
  const char* body = data + header.bodyOffset;
  const std::size_t bodySize = size - header.bodyOffset;
  LabelFeed feed(path, cloud, scale);
  const Error truncated{path, "the body ends inside the vertex rows", ErrorKind::Format};
  const char* nanLoss =
      "the file has no label field, and adding one would drop its points with NaN coordinates";

  if (binary) {
    std::string out(data, size);
    char* outBody = out.data() + header.bodyOffset;
    std::size_t pos = 0;
    std::vector<std::size_t> offsets;
    // A row of an element without properties is no bytes, however many the header claims
    // (2^64 - 1 of them spun here); every other row takes at least a byte, so the loops below
    // end with the body.
    for (std::size_t ei = 0; ei < vi; ++ei)
      for (std::size_t i = 0;
           i < header.elements[ei].count && !header.elements[ei].properties.empty(); ++i)
        if (!binaryRowOffsets(header.elements[ei], body, bodySize, pos, swap, offsets))
          return truncated;
    auto get = [&](int k) {
      return readScalar(body + offsets[static_cast<std::size_t>(k)],
                        vertex.properties[static_cast<std::size_t>(k)].type, swap);
    };
    for (std::size_t i = 0; i < vertex.count; ++i) {
      if (!binaryRowOffsets(vertex, body, bodySize, pos, swap, offsets))
        return truncated;
      bool keep = false;
      uint32_t label = 0;
      if (!feed.next(get(ix), get(iy), get(iz), keep, label))
        return feed.error();
      if (!keep && !addField)
        writeLabelScalar(outBody + offsets[static_cast<std::size_t>(il)], lp.type, label, swap);
    }
    if (Status s = feed.finish(); !s.ok())
      return s;
    if (addField)
      return feed.keptAsIs() ? Error{path, nanLoss, ErrorKind::Unsupported}
                             : rewriteWithLabels(path, cloud, header, vertex);
    return writeFileAtomically(path, out);
  }

  // Ascii: only the label tokens change; every other byte (spacing, number text, comments,
  // the other elements) is copied.
  if (std::string reason = asciiRowsBeyondBody(header, bodySize); !reason.empty())
    return Error{path, reason, ErrorKind::Format};
  TokenSplice splice(data, size);
  TokenCursor cursor(body, body + bodySize);
  std::vector<std::string_view> tokens;
  for (std::size_t ei = 0; ei < vi; ++ei)
    for (std::size_t i = 0;
         i < header.elements[ei].count && !header.elements[ei].properties.empty(); ++i)
      if (!asciiRowTokens(header.elements[ei], cursor, tokens))
        return truncated;
  for (std::size_t i = 0; i < vertex.count; ++i) {
    if (!asciiRowTokens(vertex, cursor, tokens))
      return truncated;
    bool keep = false;
    uint32_t label = 0;
    if (!feed.next(tokenValue(tokens[ix]), tokenValue(tokens[iy]), tokenValue(tokens[iz]), keep,
                   label))
      return feed.error();
    if (keep || addField)
      continue;
    const std::string_view old = tokens[static_cast<std::size_t>(il)];
    splice.replace(old, labelToken(label, old));
  }
  if (Status s = feed.finish(); !s.ok())
    return s;
  if (addField)
    return feed.keptAsIs() ? Error{path, nanLoss, ErrorKind::Unsupported}
                           : rewriteWithLabels(path, cloud, header, vertex);
  return writeFileAtomically(path, splice.finish());
}

}  // namespace peduncle::core::detail
