// PCD reading and writing: ascii, binary and binary_compressed (LZF, through liblzf).

#include <liblzf/lzf.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <limits>
#include <sstream>

#include "FormatCommon.h"
#include "LabelPatch.h"
#include "peduncle/core/base/AtomicFile.h"

namespace peduncle::core::detail {

namespace {

constexpr int kMaxHeaderLines = 256;

struct PcdField {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0;  ///< byte offset inside a point record
  ScalarType scalar = ScalarType::Float32;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t width = 0, height = 1, points = 0;
  bool sawPoints = false, sawWidth = false;
  std::string data;  ///< ascii, binary, binary_compressed
  SensorPose viewpoint;
  bool hasViewpoint = false;
  bool posePresentComment = false;  ///< our writer's comment: the default VIEWPOINT is a pose
  std::size_t recordSize = 0;
  std::size_t bodyOffset = 0;
};

bool scalarFor(char type, std::size_t size, ScalarType& out) {
  switch (type) {
    case 'F':
      if (size == 4)
        out = ScalarType::Float32;
      else if (size == 8)
        out = ScalarType::Float64;
      else
        return false;
      return true;
    case 'I':
      if (size == 1)
        out = ScalarType::Int8;
      else if (size == 2)
        out = ScalarType::Int16;
      else if (size == 4)
        out = ScalarType::Int32;
      else if (size == 8)
        out = ScalarType::Int64;
      else
        return false;
      return true;
    case 'U':
      if (size == 1)
        out = ScalarType::UInt8;
      else if (size == 2)
        out = ScalarType::UInt16;
      else if (size == 4)
        out = ScalarType::UInt32;
      else if (size == 8)
        out = ScalarType::UInt64;
      else
        return false;
      return true;
    default:
      return false;
  }
}

std::string parseHeader(const char* data, std::size_t size, PcdHeader& h) {
  std::size_t pos = 0;
  std::vector<std::string> sizes, types, counts;
  for (int lineNo = 1;; ++lineNo) {
    if (lineNo > kMaxHeaderLines || pos >= size)
      return pos >= size ? "PCD header ends before its DATA line (file is truncated)"
                         : "no DATA line in the first " + std::to_string(kMaxHeaderLines) +
                               " lines; not a PCD file";
    const char* nl = static_cast<const char*>(std::memchr(data + pos, '\n', size - pos));
    const std::size_t end = nl ? static_cast<std::size_t>(nl - data) : size;
    std::string_view line(data + pos, end - pos);
    pos = nl ? end + 1 : size;
    if (line.find('\0') != std::string_view::npos)
      return "PCD header line " + std::to_string(lineNo) + " holds binary data; not a PCD file";
    const auto w = splitWords(line);
    if (!w.empty() && w[0][0] == '#' && line.find(kPosePresentComment) != std::string_view::npos)
      h.posePresentComment = true;
    if (w.empty() || w[0][0] == '#')
      continue;
    const std::string where = " (header line " + std::to_string(lineNo) + ")";
    const std::string& key = w[0];
    std::vector<std::string> args(w.begin() + 1, w.end());
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (const auto& name : args)
        h.fields.push_back(PcdField{name});
    } else if (key == "SIZE") {
      sizes = args;
    } else if (key == "TYPE") {
      types = args;
    } else if (key == "COUNT") {
      counts = args;
    } else if (key == "WIDTH") {
      if (args.size() != 1 || !parseSize(args[0], h.width))
        return "malformed WIDTH" + where;
      h.sawWidth = true;
    } else if (key == "HEIGHT") {
      if (args.size() != 1 || !parseSize(args[0], h.height))
        return "malformed HEIGHT" + where;
    } else if (key == "POINTS") {
      if (args.size() != 1 || !parseSize(args[0], h.points))
        return "malformed POINTS" + where;
      h.sawPoints = true;
    } else if (key == "VIEWPOINT") {
      if (args.size() != 7)
        return "VIEWPOINT needs 7 numbers" + where;
      double v[7];
      for (int i = 0; i < 7; ++i)
        if (!parseNumber(args[i].data(), args[i].data() + args[i].size(), v[i]))
          return "malformed VIEWPOINT" + where;
      h.viewpoint.origin = Eigen::Vector3f(static_cast<float>(v[0]), static_cast<float>(v[1]),
                                           static_cast<float>(v[2]));
      Eigen::Quaternionf q(static_cast<float>(v[3]), static_cast<float>(v[4]),
                           static_cast<float>(v[5]), static_cast<float>(v[6]));
      if (q.norm() > 1e-6f)
        h.viewpoint.orientation = q.normalized();
      h.hasViewpoint = !h.viewpoint.isIdentity();
    } else if (key == "DATA") {
      if (args.size() != 1)
        return "malformed DATA line" + where;
      h.data = args[0];
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        return "unknown PCD DATA encoding '" + h.data + "'" + where;
      h.bodyOffset = pos;
      break;
    } else {
      if (lineNo == 1 || h.fields.empty())
        return "not a PCD file (unexpected first header line '" + key.substr(0, 24) + "')";
      return "unknown PCD header keyword '" + key.substr(0, 24) + "'" + where;
    }
  }
  if (h.fields.empty())
    return "PCD header has no FIELDS";
  if (sizes.size() != h.fields.size() || types.size() != h.fields.size())
    return "PCD header: FIELDS, SIZE and TYPE list different numbers of entries (" +
           std::to_string(h.fields.size()) + ", " + std::to_string(sizes.size()) + ", " +
           std::to_string(types.size()) + ")";
  if (!counts.empty() && counts.size() != h.fields.size())
    return "PCD header: COUNT lists " + std::to_string(counts.size()) + " entries for " +
           std::to_string(h.fields.size()) + " fields";
  if (h.fields.size() > kMaxValuesPerPoint)
    return "PCD header: FIELDS lists " + std::to_string(h.fields.size()) + " fields, more than " +
           std::to_string(kMaxValuesPerPoint);
  std::size_t offset = 0, values = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    PcdField& f = h.fields[i];
    if (!parseSize(sizes[i], f.size) || types[i].size() != 1 ||
        !scalarFor(types[i][0], f.size, f.scalar))
      return "PCD field '" + f.name.substr(0, 24) + "' has an unsupported type " +
             types[i].substr(0, 8) + sizes[i].substr(0, 24);
    f.type = types[i][0];
    if (!counts.empty() && (!parseSize(counts[i], f.count) || f.count == 0))
      return "PCD field '" + f.name.substr(0, 24) + "' has a bad COUNT '" +
             counts[i].substr(0, 24) + "'";
    // Checked: a COUNT of 2^62 times a SIZE of 8 must not wrap to a small record.
    if (f.count > kMaxValuesPerPoint || !checkedAdd(values, f.count, values) ||
        values > kMaxValuesPerPoint)
      return "PCD header: COUNT of field '" + f.name.substr(0, 24) + "' (" +
             counts[i].substr(0, 24) + ") makes more than " + std::to_string(kMaxValuesPerPoint) +
             " values per point";
    f.offset = offset;
    offset += f.size * f.count;  // at most 4096 values of 8 bytes: cannot overflow
  }
  h.recordSize = offset;
  if (!h.sawWidth && h.sawPoints)
    h.width = h.points;
  std::size_t wh = 0;
  if (!checkedMul(h.width, h.height, wh))
    return "PCD header: WIDTH x HEIGHT overflows (" + std::to_string(h.width) + " x " +
           std::to_string(h.height) + ")";
  if (!h.sawPoints)
    h.points = wh;
  if (wh != h.points)
    return "PCD header: WIDTH x HEIGHT (" + std::to_string(h.width) + " x " +
           std::to_string(h.height) + ") does not equal POINTS (" + std::to_string(h.points) + ")";
  if (h.points > std::numeric_limits<uint32_t>::max())
    return "PCD header declares " + std::to_string(h.points) + " points, more than supported (" +
           withCommas(std::numeric_limits<uint32_t>::max()) + ")";
  // An ascii value needs at least a byte: nothing is reserved for points the body cannot hold.
  // (Binary bodies are checked against the record size when they are read.)
  const std::size_t bodySize = size - h.bodyOffset;
  std::size_t claimed = 0;
  if (h.data == "ascii" && (!checkedMul(h.points, values, claimed) || claimed > bodySize))
    return "the header declares " + withCommas(h.points) + " points of " + std::to_string(values) +
           " values, more than the " + withCommas(bodySize) + " bytes after the header can hold";
  return {};
}

int fieldIndex(const PcdHeader& h, const std::vector<std::string>& names) {
  std::vector<std::string> all;
  for (const auto& f : h.fields)
    all.push_back(f.name);
  return findField(all, names);
}

}  // namespace

bool looksLikePcd(const char* data, std::size_t size) {
  // A PCD file starts with comment lines and/or VERSION / FIELDS.
  std::size_t pos = 0;
  while (pos < size && pos < 4096) {
    while (pos < size && std::isspace(static_cast<unsigned char>(data[pos])))
      ++pos;
    if (pos >= size)
      return false;
    if (data[pos] == '#') {
      const char* nl = static_cast<const char*>(std::memchr(data + pos, '\n', size - pos));
      if (!nl)
        return false;
      pos = static_cast<std::size_t>(nl - data) + 1;
      continue;
    }
    auto starts = [&](const char* w) {
      const std::size_t n = std::strlen(w);
      return size - pos >= n && std::memcmp(data + pos, w, n) == 0;
    };
    return starts("VERSION") || starts("FIELDS");
  }
  return false;
}

Result<LoadedCloud> readPcd(const std::string& path, const char* data, std::size_t size,
                            const ReadOptions& options, Progress* progress) {
  PcdHeader h;
  if (std::string reason = parseHeader(data, size, h); !reason.empty())
    return Error{path, reason, ErrorKind::Format};

  const int ix = fieldIndex(h, {"x"}), iy = fieldIndex(h, {"y"}), iz = fieldIndex(h, {"z"});
  if (ix < 0 || iy < 0 || iz < 0)
    return Error{path, "the PCD file has no x, y and z fields", ErrorKind::Format};
  const int iPacked = fieldIndex(h, {"rgb", "rgba"});
  const int iLabel = fieldIndex(h, labelFieldNames());
  const int iScore = fieldIndex(h, scoreFieldNames());
  if (iPacked >= 0 && h.fields[iPacked].size != 4)
    return Error{path, "packed colour field '" + h.fields[iPacked].name + "' is not 4 bytes",
                 ErrorKind::Format};

  const char* body = data + h.bodyOffset;
  const std::size_t bodySize = size - h.bodyOffset;
  const std::size_t n = h.points;

  // Where field k of point i lives: base[k] + i * stride[k].
  std::vector<const char*> base(h.fields.size());
  std::vector<std::size_t> stride(h.fields.size());
  std::vector<char> decompressed;
  if (h.data == "binary") {
    if (h.recordSize && n > bodySize / h.recordSize)
      return Error{path,
                   "truncated binary body: the header declares " + withCommas(n) + " points of " +
                       std::to_string(h.recordSize) + " bytes (" + withCommas(n * h.recordSize) +
                       " bytes) but only " + withCommas(bodySize) + " bytes follow the header",
                   ErrorKind::Format};
    for (std::size_t k = 0; k < h.fields.size(); ++k) {
      base[k] = body + h.fields[k].offset;
      stride[k] = h.recordSize;
    }
  } else if (h.data == "binary_compressed") {
    if (bodySize < 8)
      return Error{path, "truncated binary_compressed body: no size words after the header",
                   ErrorKind::Format};
    uint32_t compressedSize, rawSize;
    std::memcpy(&compressedSize, body, 4);
    std::memcpy(&rawSize, body + 4, 4);
    if (compressedSize > bodySize - 8)
      return Error{path,
                   "truncated binary_compressed body: " + withCommas(compressedSize) +
                       " compressed bytes declared but only " + withCommas(bodySize - 8) +
                       " follow",
                   ErrorKind::Format};
    std::size_t needed = 0;
    if (!checkedMul(n, h.recordSize, needed) || std::size_t(rawSize) != needed)
      return Error{path,
                   "binary_compressed body holds " + withCommas(rawSize) +
                       " bytes uncompressed, but the header's " + withCommas(n) + " points need " +
                       (needed || !n ? withCommas(needed) : std::string("more than 2^64")),
                   ErrorKind::Format};
    if (rawSize > 0 && compressedSize == 0)
      return Error{path,
                   "binary_compressed body is corrupt: " + withCommas(rawSize) +
                       " bytes from an empty compressed block",
                   ErrorKind::Format};
    // LZF turns at most 3 bytes into 264 (a long back-reference): a larger claim is a lie, and
    // must not make us allocate it.
    if (std::size_t(rawSize) / 88 > std::size_t(compressedSize) + 1)
      return Error{path,
                   "binary_compressed body is corrupt: " + withCommas(compressedSize) +
                       " compressed bytes cannot hold " + withCommas(rawSize) + " bytes",
                   ErrorKind::Format};
    decompressed.resize(rawSize);
    if (rawSize > 0) {
      const unsigned int got = lzf_decompress(body + 8, compressedSize, decompressed.data(),
                                              static_cast<unsigned int>(rawSize));
      if (got != rawSize)
        return Error{path, "binary_compressed body is corrupt (LZF decompression failed)",
                     ErrorKind::Format};
    }
    // Decompressed data is stored field by field (column-major).
    for (std::size_t k = 0; k < h.fields.size(); ++k) {
      base[k] = decompressed.data() + n * h.fields[k].offset;
      stride[k] = h.fields[k].size * h.fields[k].count;
    }
  }

  CloudBuilder builder(path, options,
                       h.data == "ascii" ? std::min(n, bodySize / (2 * h.fields.size())) : n,
                       iScore >= 0);
  CloudFileInfo& info = builder.info();
  info.format = CloudFormat::Pcd;
  info.encoding = h.data;
  for (const auto& f : h.fields)
    if (f.name != "_")
      info.fields.push_back(f.name);
  info.pointsInFile = n;
  info.width = h.width;
  info.height = h.height;
  info.hasColour = iPacked >= 0;
  info.hasScores = iScore >= 0;
  // PCL writes a VIEWPOINT into every file, the default (0 0 0 1 0 0 0) when it knows none, so
  // only a VIEWPOINT other than the default is a pose; an organized cloud (HEIGHT > 1) is one
  // sensor's image grid, in that sensor's frame unless its VIEWPOINT says otherwise.
  h.viewpoint.present = h.hasViewpoint || h.height > 1 || h.posePresentComment;
  info.hasSensorPose = h.viewpoint.present;
  builder.cloud().setSensorPose(h.viewpoint);
  if (iLabel >= 0) {
    info.labelField = h.fields[iLabel].name;
    builder.requireLabels();
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t progressStep = 1 << 18;

  if (h.data == "ascii") {
    std::size_t valuesPerPoint = 0;
    for (const auto& f : h.fields)
      valuesPerPoint += f.count;
    std::vector<std::size_t> firstValue(h.fields.size());
    for (std::size_t k = 0, v = 0; k < h.fields.size(); v += h.fields[k].count, ++k)
      firstValue[k] = v;
    std::vector<double> values(valuesPerPoint);
    uint32_t packedBits = 0;
    const char* p = body;
    const char* end = body + bodySize;
    int line = 1;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t v = 0; v < valuesPerPoint; ++v) {
        while (p < end && std::isspace(static_cast<unsigned char>(*p))) {
          if (*p == '\n')
            ++line;
          ++p;
        }
        if (p >= end)
          return Error{path,
                       "the header declares " + withCommas(n) +
                           " points but the ascii body ends after " + withCommas(i),
                       ErrorKind::Format};
        const char* start = p;
        while (p < end && !std::isspace(static_cast<unsigned char>(*p)))
          ++p;
        const bool isPacked = iPacked >= 0 && v == firstValue[iPacked];
        if (isPacked) {
          // PCL writes packed rgb as the integer holding the bits; older writers as a float.
          uint32_t bits = 0;
          auto [q, ec] = std::from_chars(start, p, bits);
          if (ec != std::errc() || q != p) {
            double d;
            if (!parseNumber(start, p, d))
              return Error{path,
                           "body line " + std::to_string(line) + ": '" +
                               std::string(start, std::min<std::ptrdiff_t>(p - start, 24)) +
                               "' is not a number",
                           ErrorKind::Format};
            const float f = static_cast<float>(d);
            std::memcpy(&bits, &f, 4);
          }
          packedBits = bits;
          values[v] = 0;
        } else if (!parseNumber(start, p, values[v])) {
          return Error{path,
                       "body line " + std::to_string(line) + ": '" +
                           std::string(start, std::min<std::ptrdiff_t>(p - start, 24)) +
                           "' is not a number",
                       ErrorKind::Format};
        }
      }
      const Rgb colour = iPacked >= 0 ? unpackRgb(packedBits) : Rgb{255, 255, 255};
      if (!builder.add(static_cast<float>(values[firstValue[ix]]),
                       static_cast<float>(values[firstValue[iy]]),
                       static_cast<float>(values[firstValue[iz]]), colour,
                       iLabel >= 0 ? values[firstValue[iLabel]] : nan,
                       iScore >= 0 ? static_cast<float>(values[firstValue[iScore]]) : 0.0f))
        return Error{path, builder.error(), ErrorKind::Format};
      if ((i + 1) % progressStep == 0) {
        if (isCancelled(progress))
          return Error::cancelled(path);
        reportProgress(progress, double(i + 1) / double(n), "Reading " + path);
      }
    }
  } else {
    const PcdField& fx = h.fields[ix];
    const bool fastXyz = fx.scalar == ScalarType::Float32 &&
                         h.fields[iy].scalar == ScalarType::Float32 &&
                         h.fields[iz].scalar == ScalarType::Float32;
    auto get = [&](int k, std::size_t i) {
      return readScalar(base[k] + i * stride[k], h.fields[k].scalar, false);
    };
    for (std::size_t i = 0; i < n; ++i) {
      float x, y, z;
      if (fastXyz) {
        std::memcpy(&x, base[ix] + i * stride[ix], 4);
        std::memcpy(&y, base[iy] + i * stride[iy], 4);
        std::memcpy(&z, base[iz] + i * stride[iz], 4);
      } else {
        x = static_cast<float>(get(ix, i));
        y = static_cast<float>(get(iy, i));
        z = static_cast<float>(get(iz, i));
      }
      const Rgb colour = iPacked >= 0
                             ? unpackRgb(readBits32(base[iPacked] + i * stride[iPacked], false))
                             : Rgb{255, 255, 255};
      if (!builder.add(x, y, z, colour, iLabel >= 0 ? get(iLabel, i) : nan,
                       iScore >= 0 ? static_cast<float>(get(iScore, i)) : 0.0f))
        return Error{path, builder.error(), ErrorKind::Format};
      if ((i + 1) % progressStep == 0) {
        if (isCancelled(progress))
          return Error::cancelled(path);
        reportProgress(progress, double(i + 1) / double(n), "Reading " + path);
      }
    }
  }
  reportProgress(progress, 1.0, "Read " + path);
  return builder.finish();
}

Status writePcd(const std::string& path, const LabeledCloud& cloud, const WriteOptions& options) {
  const bool withScores = options.writeScores && cloud.hasScores();
  const PcdEncoding encoding = options.ascii ? PcdEncoding::Ascii : options.pcdEncoding;
  const std::size_t n = cloud.size();
  const auto& pose = cloud.sensorPose();
  const auto& extras = options.extraFields;
  std::string names = "x y z rgb label", sizes = "4 4 4 4 4", types = "F F F U U",
              counts = "1 1 1 1 1";
  if (withScores) {
    names += " score";
    sizes += " 4";
    types += " F";
    counts += " 1";
  }
  for (const auto& extra : extras) {
    names += " " + extra.name;
    sizes += " 4";
    types += " U";
    counts += " 1";
  }
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format (written by Peduncle Studio)\n";
  // A pose that is there but is the default VIEWPOINT (a sensor's own frame) is marked, or it
  // would read back as no pose.
  if (pose.present && pose.isIdentity())
    header << "# " << kPosePresentComment << "\n";
  header << "VERSION 0.7\n"
         << "FIELDS " << names << "\nSIZE " << sizes << "\nTYPE " << types << "\nCOUNT " << counts
         << "\nWIDTH " << n << "\nHEIGHT 1\n";
  header.precision(9);
  header << "VIEWPOINT " << pose.origin.x() << " " << pose.origin.y() << " " << pose.origin.z()
         << " " << pose.orientation.w() << " " << pose.orientation.x() << " "
         << pose.orientation.y() << " " << pose.orientation.z() << "\n"
         << "POINTS " << n << "\n"
         << "DATA "
         << (encoding == PcdEncoding::Ascii    ? "ascii"
             : encoding == PcdEncoding::Binary ? "binary"
                                               : "binary_compressed")
         << "\n";
  const std::size_t scalars = withScores ? 24 : 20;
  const std::size_t record = scalars + 4 * extras.size();
  const auto& pos = cloud.positions();
  const auto& col = cloud.colours();
  const auto& lab = cloud.labels();

  return writeFileAtomically(path, [&](std::ostream& out) -> std::string {
    out << header.str();
    if (encoding == PcdEncoding::Ascii) {
      writeAsciiPoints(out, cloud, withScores, true, extras);
      return {};
    }
    if (encoding == PcdEncoding::Binary) {
      std::vector<char> buffer;
      const std::size_t chunk = 1 << 16;
      buffer.resize(chunk * record);
      for (std::size_t start = 0; start < n; start += chunk) {
        const std::size_t m = std::min(chunk, n - start);
        char* p = buffer.data();
        for (std::size_t i = start; i < start + m; ++i) {
          const uint32_t rgb = packRgb(col[i]);
          std::memcpy(p, pos[i].data(), 12);
          std::memcpy(p + 12, &rgb, 4);
          std::memcpy(p + 16, &lab[i], 4);
          if (withScores)
            std::memcpy(p + 20, &cloud.scores()[i], 4);
          for (std::size_t e = 0; e < extras.size(); ++e)
            std::memcpy(p + scalars + 4 * e, &(*extras[e].values)[i], 4);
          p += record;
        }
        out.write(buffer.data(), static_cast<std::streamsize>(m * record));
      }
      return {};
    }
    // binary_compressed: columns x, y, z, rgb, label[, score], then LZF.
    std::vector<char> raw(n * record);
    for (std::size_t i = 0; i < n; ++i) {
      const uint32_t rgb = packRgb(col[i]);
      std::memcpy(raw.data() + 4 * i, &pos[i].x(), 4);
      std::memcpy(raw.data() + 4 * (n + i), &pos[i].y(), 4);
      std::memcpy(raw.data() + 4 * (2 * n + i), &pos[i].z(), 4);
      std::memcpy(raw.data() + 4 * (3 * n + i), &rgb, 4);
      std::memcpy(raw.data() + 4 * (4 * n + i), &lab[i], 4);
      if (withScores)
        std::memcpy(raw.data() + 4 * (5 * n + i), &cloud.scores()[i], 4);
      for (std::size_t e = 0; e < extras.size(); ++e)
        std::memcpy(raw.data() + scalars * n + 4 * (e * n + i), &(*extras[e].values)[i], 4);
    }
    if (raw.size() > std::numeric_limits<uint32_t>::max() / 2)
      return "cloud too large for binary_compressed PCD";
    // LZF can expand incompressible data slightly; leave generous room.
    std::vector<char> packed(raw.size() + raw.size() / 16 + 64);
    unsigned int packedSize = 0;
    if (!raw.empty()) {
      packedSize = lzf_compress(raw.data(), static_cast<unsigned int>(raw.size()), packed.data(),
                                static_cast<unsigned int>(packed.size()));
      if (packedSize == 0)
        return "LZF compression failed";
    }
    const uint32_t sizeWords[2] = {packedSize, static_cast<uint32_t>(raw.size())};
    out.write(reinterpret_cast<const char*>(sizeWords), 8);
    out.write(packed.data(), packedSize);
    return {};
  });
}

Status patchPcdLabels(const std::string& path, const char* data, std::size_t size,
                      const LabeledCloud& cloud, float scale) {
  PcdHeader h;
  if (std::string reason = parseHeader(data, size, h); !reason.empty())
    return Error{path, reason, ErrorKind::Format};
  const int ix = fieldIndex(h, {"x"}), iy = fieldIndex(h, {"y"}), iz = fieldIndex(h, {"z"});
  if (ix < 0 || iy < 0 || iz < 0)
    return Error{path, "the PCD file has no x, y and z fields", ErrorKind::Format};
  const int il = fieldIndex(h, labelFieldNames());
  // Without a label field the file is rewritten by our writer, which adds one: only when it
  // holds nothing that writer would not reproduce exactly.
  const bool addField = il < 0;
  if (addField) {
    if (h.height != 1)
      return Error{path,
                   "the file has no label field, and adding one would lose its organized layout",
                   ErrorKind::Unsupported};
    for (const auto& f : h.fields) {
      const bool isFloat = f.type == 'F' && f.size == 4 && f.count == 1;
      const bool ok =
          ((f.name == "x" || f.name == "y" || f.name == "z" || f.name == "score") && isFloat) ||
          (f.name == "rgb" && f.size == 4 && f.count == 1);
      if (!ok)
        return Error{path,
                     "the file has no label field, and adding one would lose the field '" +
                         f.name.substr(0, 24) + "' (" + f.type + std::to_string(f.size) + ")",
                     ErrorKind::Unsupported};
    }
  }
  const PcdField lf = addField ? PcdField{"label", 4, 'U', 1, 0, ScalarType::UInt32}
                               : h.fields[static_cast<std::size_t>(il)];
  LabelFeed feed(path, cloud, scale);
  auto rewrite = [&]() -> Status {
    if (feed.keptAsIs())
      return Error{path,
                   "the file has no label field, and adding one would drop its points with NaN "
                   "coordinates",
                   ErrorKind::Unsupported};
    WriteOptions options;
    options.format = CloudFormat::Pcd;
    options.ascii = h.data == "ascii";
    options.pcdEncoding =
        h.data == "binary_compressed" ? PcdEncoding::BinaryCompressed : PcdEncoding::Binary;
    options.writeScores = fieldIndex(h, {"score"}) >= 0;
    return writePcd(path, cloud, options);
  };
  if (lf.count != 1)
    return Error{
        path,
        "the label field '" + lf.name + "' holds " + std::to_string(lf.count) + " values per point",
        ErrorKind::Unsupported};
  if (std::string reason = labelsFit(cloud, lf.scalar, lf.name); !reason.empty())
    return Error{path, reason, ErrorKind::Unsupported};

  const char* body = data + h.bodyOffset;
  const std::size_t bodySize = size - h.bodyOffset;
  const std::size_t n = h.points;
  const auto at = [&](std::size_t k) -> const PcdField& { return h.fields[k]; };

  if (h.data == "ascii") {
    std::size_t valuesPerPoint = 0;
    std::vector<std::size_t> firstValue(h.fields.size());
    for (std::size_t k = 0; k < h.fields.size(); ++k) {
      firstValue[k] = valuesPerPoint;
      valuesPerPoint += h.fields[k].count;
    }
    TokenSplice splice(data, size);
    TokenCursor cursor(body, body + bodySize);
    std::vector<std::string_view> tokens(valuesPerPoint);
    for (std::size_t i = 0; i < n; ++i) {
      for (auto& t : tokens)
        if (!cursor.next(t))
          return Error{path, "the ascii body ends before its last point", ErrorKind::Format};
      auto value = [&](int k) {
        const std::string_view t = tokens[firstValue[static_cast<std::size_t>(k)]];
        double v = std::numeric_limits<double>::quiet_NaN();
        parseNumber(t.data(), t.data() + t.size(), v);
        return v;
      };
      bool keep = false;
      uint32_t label = 0;
      if (!feed.next(value(ix), value(iy), value(iz), keep, label))
        return feed.error();
      if (keep || addField)
        continue;
      const std::string_view old = tokens[firstValue[static_cast<std::size_t>(il)]];
      splice.replace(old, labelToken(label, old));
    }
    if (Status st = feed.finish(); !st.ok())
      return st;
    if (addField)
      return rewrite();
    return writeFileAtomically(path, splice.finish());
  }

  // Binary: records of recordSize bytes. binary_compressed: the same bytes column by column,
  // LZF-compressed after two size words.
  std::string raw;
  std::size_t compressedSize = 0;
  if (h.data == "binary") {
    if (h.recordSize && n > bodySize / h.recordSize)
      return Error{path, "truncated binary body", ErrorKind::Format};
  } else {
    uint32_t words[2] = {0, 0};
    if (bodySize < 8)
      return Error{path, "truncated binary_compressed body", ErrorKind::Format};
    std::memcpy(words, body, 8);
    std::size_t needed = 0;
    if (words[0] > bodySize - 8 || !checkedMul(n, h.recordSize, needed) || words[1] != needed ||
        (needed && std::size_t(words[1]) / 88 > std::size_t(words[0]) + 1))
      return Error{path, "the binary_compressed body does not match its header", ErrorKind::Format};
    compressedSize = words[0];
    raw.resize(needed);
    if (needed &&
        lzf_decompress(body + 8, words[0], raw.data(), static_cast<unsigned int>(needed)) != needed)
      return Error{path, "binary_compressed body is corrupt (LZF decompression failed)",
                   ErrorKind::Format};
  }
  const bool compressed = h.data == "binary_compressed";
  std::string out = compressed ? raw : std::string(data, size);
  const char* in = compressed ? raw.data() : body;
  char* target = compressed ? out.data() : out.data() + h.bodyOffset;
  auto offsetOf = [&](std::size_t k, std::size_t i) {
    return compressed ? n * at(k).offset + i * at(k).size * at(k).count
                      : i * h.recordSize + at(k).offset;
  };
  auto get = [&](int k, std::size_t i) {
    const auto kk = static_cast<std::size_t>(k);
    return readScalar(in + offsetOf(kk, i), at(kk).scalar, false);
  };
  for (std::size_t i = 0; i < n; ++i) {
    bool keep = false;
    uint32_t label = 0;
    if (!feed.next(get(ix, i), get(iy, i), get(iz, i), keep, label))
      return feed.error();
    if (!keep && !addField)
      writeLabelScalar(target + offsetOf(static_cast<std::size_t>(il), i), lf.scalar, label, false);
  }
  if (Status st = feed.finish(); !st.ok())
    return st;
  if (addField)
    return rewrite();
  if (!compressed)
    return writeFileAtomically(path, out);
  if (out.size() > std::numeric_limits<uint32_t>::max() / 2)
    return Error{path, "cloud too large for binary_compressed PCD", ErrorKind::Unsupported};
  std::string packed(out.size() + out.size() / 16 + 64, '\0');
  unsigned int packedSize = 0;
  if (!out.empty()) {
    packedSize = lzf_compress(out.data(), static_cast<unsigned int>(out.size()), packed.data(),
                              static_cast<unsigned int>(packed.size()));
    if (packedSize == 0)
      return Error{path, "LZF compression failed", ErrorKind::Internal};
  }
  // The header as it was, the new block, and whatever followed the old block.
  std::string file(data, h.bodyOffset);
  const uint32_t words[2] = {packedSize, static_cast<uint32_t>(out.size())};
  file.append(reinterpret_cast<const char*>(words), 8);
  file.append(packed.data(), packedSize);
  file.append(body + 8 + compressedSize, bodySize - 8 - compressedSize);
  return writeFileAtomically(path, file);
}

}  // namespace peduncle::core::detail
