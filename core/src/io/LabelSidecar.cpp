#include "peduncle/core/io/LabelSidecar.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <system_error>

#include "base/FileBytes.h"
#include "peduncle/core/base/AtomicFile.h"
#include "peduncle/core/cloud/LabelSchema.h"

namespace peduncle::core {

namespace {

constexpr std::string_view kMagic = "peduncle-labels";
constexpr unsigned kVersion = 1;

std::string hex64(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

/// A line as it may appear in a message: at most 40 characters, unprintable bytes as '?'.
std::string excerpt(std::string_view line) {
  constexpr std::size_t kMax = 40;
  std::string out;
  for (char c : line.substr(0, kMax))
    out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (line.size() > kMax)
    out += "...";
  return "'" + out + "'";
}

/// Whole-string unsigned parse; false on anything but digits that fit.
template <typename T>
bool parseUnsigned(std::string_view s, T& value, int base = 10) {
  if (s.empty())
    return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value, base);
  return ec == std::errc() && ptr == s.data() + s.size();
}

/// Walks the header line by line; lines lose their '\n' and a trailing '\r'.
class LineCursor {
 public:
  LineCursor(const char* begin, const char* end) : m_pos(begin), m_end(end) {}

  bool next(std::string_view& line) {
    if (m_pos == m_end)
      return false;
    const char* nl = static_cast<const char*>(std::memchr(m_pos, '\n', m_end - m_pos));
    const char* stop = nl ? nl : m_end;
    line = std::string_view(m_pos, static_cast<std::size_t>(stop - m_pos));
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    m_pos = nl ? nl + 1 : m_end;
    ++m_number;
    return true;
  }
  const char* position() const { return m_pos; }
  std::size_t number() const { return m_number; }

 private:
  const char* m_pos;
  const char* m_end;
  std::size_t m_number = 0;
};

/// Ids of the schema as a lookup table (ids are small).
std::vector<char> allowedLabels() {
  const auto& classes = LabelSchema::instance().classes();
  uint32_t maxId = 0;
  for (const auto& c : classes)
    maxId = std::max(maxId, c.id);
  std::vector<char> allowed(static_cast<std::size_t>(maxId) + 1, 0);
  for (const auto& c : classes)
    allowed[c.id] = 1;
  return allowed;
}

Result<std::string> readWholeFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status))
    return Error{path, "cannot read labels: the file does not exist", ErrorKind::Io};
  if (fs::is_directory(status))
    return Error{path, "cannot read labels: is a directory", ErrorKind::Io};
  if (!fs::is_regular_file(status))  // a FIFO or a device would block the read below
    return Error{path, "cannot read labels: not a regular file", ErrorKind::Io};
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe)
      return Error{path, std::string("cannot read labels: ") + std::strerror(errno), ErrorKind::Io};
  }
  std::string bytes = detail::readFileBytes(path);
  if (bytes.empty())
    return Error{path, "not a label sidecar: the file is empty", ErrorKind::Format};
  return bytes;
}

}  // namespace

uint64_t positionsChecksum(const LabeledCloud& cloud) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float),
                "positions must be packed xyz floats");
  const auto& p = cloud.positions();
  return detail::fnv1a64(p.data(), p.size() * sizeof(Eigen::Vector3f), detail::kFnv1a64OffsetBasis);
}

std::string sidecarPath(const std::string& cloudPath) {
  return cloudPath + ".labels";
}

namespace {

Status writeSidecarText(const std::string& path, std::size_t points, uint64_t checksum,
                        const std::string& source, const std::vector<uint32_t>& labels) {
  if (source.find_first_of("\r\n") != std::string::npos)
    return Error{path, "cannot write labels: the source path contains a line break",
                 ErrorKind::Invalid};
  if (labels.size() != points)
    return Error{path,
                 "cannot write labels: " + std::to_string(labels.size()) + " labels for " +
                     std::to_string(points) + " points",
                 ErrorKind::Invalid};
  const auto allowed = allowedLabels();
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= allowed.size() || !allowed[labels[i]])
      return Error{path,
                   "cannot write labels: point " + std::to_string(i) + " has label " +
                       std::to_string(labels[i]) + ", which is not in the label schema (" +
                       LabelSchema::instance().describe() + ")",
                   ErrorKind::Invalid};

  std::string text;
  text.reserve(128 + source.size() + 2 * labels.size());
  text += kMagic;
  text += ' ' + std::to_string(kVersion) + '\n';
  text += "points " + std::to_string(points) + '\n';
  text += "checksum " + hex64(checksum) + '\n';
  text += "source " + source + '\n';
  text += "labels\n";
  char buf[16];
  for (uint32_t label : labels) {
    const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), label);
    (void)ec;  // a uint32_t always fits in 16 characters
    text.append(buf, end);
    text += '\n';
  }
  return writeFileAtomically(path, text);
}

}  // namespace

Status writeSidecar(const std::string& path, const LabeledCloud& cloud, const std::string& source) {
  // The source is checked before the checksum costs a pass over the positions.
  if (source.find_first_of("\r\n") != std::string::npos)
    return Error{path, "cannot write labels: the source path contains a line break",
                 ErrorKind::Invalid};
  return writeSidecarText(path, cloud.size(), positionsChecksum(cloud), source, cloud.labels());
}

Status writeSidecar(const std::string& path, const SidecarContents& contents) {
  return writeSidecarText(path, contents.points, contents.checksum, contents.source,
                          contents.labels);
}

Result<SidecarContents> readSidecar(const std::string& path) {
  auto bytes = readWholeFile(path);
  if (!bytes)
    return bytes.error();
  const std::string& data = bytes.value();
  const char* const end = data.data() + data.size();
  LineCursor lines(data.data(), end);
  auto fail = [&](const std::string& reason) { return Error{path, reason, ErrorKind::Format}; };
  auto failAt = [&](std::size_t line, const std::string& reason) {
    return Error{path, "line " + std::to_string(line) + ": " + reason, ErrorKind::Format};
  };

  // Magic and version.
  const std::string expected = std::string(kMagic) + " " + std::to_string(kVersion);
  std::string_view line;
  lines.next(line);
  if (line.substr(0, kMagic.size() + 1) != std::string(kMagic) + " ")
    return fail("not a label sidecar: the first line is " + excerpt(line) + ", expected '" +
                expected + "'");
  unsigned version = 0;
  if (!parseUnsigned(line.substr(kMagic.size() + 1), version))
    return fail("not a label sidecar: the first line is " + excerpt(line) + ", expected '" +
                expected + "'");
  if (version != kVersion)
    return fail("label sidecar version " + std::to_string(version) +
                " is not supported (this build reads version " + std::to_string(kVersion) + ")");

  // Header lines up to "labels".
  SidecarContents contents;
  bool havePoints = false, haveChecksum = false, haveSource = false, haveLabels = false;
  while (lines.next(line)) {
    if (line == "labels") {
      haveLabels = true;
      break;
    }
    const auto space = line.find(' ');
    const std::string_view key = line.substr(0, space);
    const std::string_view value =
        space == std::string_view::npos ? std::string_view() : line.substr(space + 1);
    bool* seen = nullptr;
    if (key == "points") {
      seen = &havePoints;
      if (!parseUnsigned(value, contents.points))
        return failAt(lines.number(), "the point count " + excerpt(value) + " is not a number");
    } else if (key == "checksum") {
      seen = &haveChecksum;
      if (value.size() != 16 || !parseUnsigned(value, contents.checksum, 16))
        return failAt(lines.number(),
                      "the checksum " + excerpt(value) + " is not 16 hexadecimal digits");
    } else if (key == "source") {
      seen = &haveSource;
      contents.source = std::string(value);
    } else if (line.empty()) {
      return failAt(lines.number(), "empty line in the header (expected 'labels')");
    } else {
      return failAt(lines.number(), "unknown header line " + excerpt(line));
    }
    if (*seen)
      return failAt(lines.number(), "'" + std::string(key) + "' is given twice");
    *seen = true;
  }
  if (!haveLabels)
    return fail("truncated: the header ends before the 'labels' line");
  if (!havePoints)
    return fail("the header has no 'points' line");
  if (!haveChecksum)
    return fail("the header has no 'checksum' line");

  // One label per line: parsed in place, no per-line strings.
  const auto allowed = allowedLabels();
  const std::size_t firstLabelLine = lines.number() + 1;
  const char* p = lines.position();
  // Every label line takes at least two bytes (digit, newline) but the last.
  contents.labels.reserve(std::min(contents.points, static_cast<std::size_t>(end - p) / 2 + 1));
  for (std::size_t i = 0; i < contents.points; ++i) {
    if (p == end)
      return fail("truncated: " + std::to_string(i) + " label lines, the header declares " +
                  std::to_string(contents.points) + " points");
    uint32_t label = 0;
    const auto [next, ec] = std::from_chars(p, end, label);
    const char* q = next;
    if (q != end && *q == '\r')
      ++q;
    const bool lineEnds = q == end || *q == '\n';
    if (ec != std::errc() || !lineEnds) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', end - p));
      std::string_view bad(p, static_cast<std::size_t>((nl ? nl : end) - p));
      if (!bad.empty() && bad.back() == '\r')
        bad.remove_suffix(1);
      const std::size_t at = firstLabelLine + i;
      if (bad.empty())
        return failAt(at, "empty line where a label was expected");
      if (ec == std::errc::result_out_of_range)
        return failAt(at, "label " + excerpt(bad) + " is too large");
      return failAt(at, "label " + excerpt(bad) + " is not a number");
    }
    if (label >= allowed.size() || !allowed[label])
      return failAt(firstLabelLine + i, "label " + std::to_string(label) +
                                            " is not in the label schema (" +
                                            LabelSchema::instance().describe() + ")");
    contents.labels.push_back(label);
    p = q == end ? end : q + 1;
  }
  // Only blank space may follow the last label.
  const char* rest =
      std::find_if(p, end, [](char c) { return !std::isspace(static_cast<unsigned char>(c)); });
  if (rest != end) {
    const std::size_t at =
        firstLabelLine + contents.points + static_cast<std::size_t>(std::count(p, rest, '\n'));
    const char* nl = static_cast<const char*>(std::memchr(rest, '\n', end - rest));
    return failAt(at, "more label lines than the " + std::to_string(contents.points) +
                          " points the header declares (" +
                          excerpt(std::string_view(rest, (nl ? nl : end) - rest)) + ")");
  }
  return contents;
}

Result<std::vector<uint32_t>> readSidecarFor(const std::string& path, const LabeledCloud& cloud) {
  auto contents = readSidecar(path);
  if (!contents)
    return contents.error();
  if (contents.value().points != cloud.size())
    return Error{path,
                 "made for " + std::to_string(contents.value().points) + " points, the cloud has " +
                     std::to_string(cloud.size()) + "; refusing to assign labels",
                 ErrorKind::Invalid};
  if (contents.value().checksum != positionsChecksum(cloud))
    return Error{path,
                 "positions checksum differs from the cloud's (the cloud was changed after the "
                 "labels were saved); refusing to assign labels",
                 ErrorKind::Invalid};
  return std::move(contents.value().labels);
}

}  // namespace peduncle::core
