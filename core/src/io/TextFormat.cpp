// Whitespace text clouds (.xyz, .txt, .pts): X Y Z [R G B [class [instance]]], the LAST-Straw
// layout, with or without a header line naming the columns.

#include <algorithm>
#include <cctype>
#include <limits>

#include "FormatCommon.h"
#include "LabelPatch.h"
#include "peduncle/core/base/AtomicFile.h"

namespace peduncle::core::detail {

namespace {

std::string lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Splits on whitespace and commas.
void tokenize(const char* begin, const char* end,
              std::vector<std::pair<const char*, const char*>>& out) {
  out.clear();
  const char* p = begin;
  auto isSep = [](char c) {
    return std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == ';';
  };
  while (p < end) {
    while (p < end && isSep(*p))
      ++p;
    const char* s = p;
    while (p < end && !isSep(*p))
      ++p;
    if (p > s)
      out.emplace_back(s, p);
  }
}

struct Columns {
  int x = 0, y = 1, z = 2, r = -1, g = -1, b = -1, label = -1, score = -1;
  std::size_t count = 0;
  std::vector<std::string> names;
};

Columns columnsFromCount(std::size_t n) {
  Columns c;
  c.count = n;
  if (n == 4) {
    c.label = 3;  // x y z label (Pheno4D)
    c.names = {"x", "y", "z", "label"};
  } else if (n >= 6) {
    c.r = 3;
    c.g = 4;
    c.b = 5;
    c.names = {"x", "y", "z", "r", "g", "b"};
    if (n >= 7) {
      c.label = 6;
      c.names.push_back("class");
    }
    if (n >= 8)
      c.names.push_back("instance");
    for (std::size_t k = c.names.size(); k < n; ++k)
      c.names.push_back("col" + std::to_string(k));
  } else {
    c.names = {"x", "y", "z"};
    for (std::size_t k = 3; k < n; ++k)
      c.names.push_back("col" + std::to_string(k));
  }
  return c;
}

bool columnsFromHeader(const std::vector<std::string>& names, Columns& c, std::string& reason) {
  c = Columns{};
  c.count = names.size();
  c.names = names;
  c.x = c.y = c.z = -1;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string n = lower(names[k]);
    const int i = static_cast<int>(k);
    if (n == "x" || n == "//x")
      c.x = i;
    else if (n == "y")
      c.y = i;
    else if (n == "z")
      c.z = i;
    else if (n == "r" || n == "red")
      c.r = i;
    else if (n == "g" || n == "green")
      c.g = i;
    else if (n == "b" || n == "blue")
      c.b = i;
    else if (c.label < 0 &&
             (n == "label" || n == "class" || n == "classification" || n == "semanticlabel" ||
              n == "scalar_classification" || n == "scalar_label"))
      c.label = i;
    else if (n == "score" || n == "scalar_score")
      c.score = i;
  }
  if (c.x < 0 || c.y < 0 || c.z < 0) {
    reason = "the header line names no x, y and z columns";
    return false;
  }
  if (c.r < 0 || c.g < 0 || c.b < 0)
    c.r = c.g = c.b = -1;
  return true;
}

/// What walkTextRows parses of each point line, and the share of the progress bar it spans.
struct WalkOptions {
  bool coloursOnly = false;  ///< parse only the colour columns (the others are only counted)
  const bool* coloursDone = nullptr;  ///< with coloursOnly: once true, parse nothing
  double progressFrom = 0, progressSpan = 1;
};

/// Walks the point lines of a text cloud: finds the columns (a header line, else the first
/// point line's count), checks every line, parses the values of the columns used into `v` and
/// calls onRow(tokens, v) per point line, in file order. The reader and the in-place label
/// writer share it, so both see the same points.
template <typename OnRow>
Status walkTextRows(const std::string& path, const char* data, std::size_t size, Progress* progress,
                    Columns& cols, OnRow&& onRow, const WalkOptions& walk = {}) {
  if (size > 0 && std::memchr(data, '\0', std::min<std::size_t>(size, 1 << 16)))
    return Error{path, "holds binary data; not a text cloud (X Y Z R G B [class [instance]])",
                 ErrorKind::Format};
  std::vector<std::pair<const char*, const char*>> tokens;
  bool haveColumns = false;
  std::vector<double> v;
  std::size_t pos = 0, lineNo = 0, lastProgress = 0;
  while (pos < size) {
    const char* nl = static_cast<const char*>(std::memchr(data + pos, '\n', size - pos));
    const std::size_t end = nl ? static_cast<std::size_t>(nl - data) : size;
    const char* lb = data + pos;
    const char* le = data + end;
    pos = nl ? end + 1 : size;
    ++lineNo;
    while (lb < le && std::isspace(static_cast<unsigned char>(*lb)))
      ++lb;
    if (lb == le)
      continue;
    bool comment = *lb == '#' || (le - lb >= 2 && lb[0] == '/' && lb[1] == '/');
    if (comment) {
      lb += (*lb == '#') ? 1 : 2;
    }
    tokenize(lb, le, tokens);
    if (tokens.empty())
      continue;
    double first;
    const bool numeric = parseNumber(tokens[0].first, tokens[0].second, first);
    if (!haveColumns) {
      if (!numeric) {
        std::vector<std::string> names;
        for (const auto& [b, e] : tokens)
          names.emplace_back(b, e);
        std::string reason;
        if (!columnsFromHeader(names, cols, reason)) {
          if (comment)
            continue;  // an ordinary comment line
          return Error{path,
                       "line " + std::to_string(lineNo) + ": " + reason +
                           " (expected X Y Z R G B [class [instance]])",
                       ErrorKind::Format};
        }
        haveColumns = true;
        continue;
      }
      if (comment)
        continue;
      if (tokens.size() > kMaxValuesPerPoint)
        return Error{path,
                     "line " + std::to_string(lineNo) + " has " + std::to_string(tokens.size()) +
                         " columns, more than " + std::to_string(kMaxValuesPerPoint),
                     ErrorKind::Format};
      if (tokens.size() < 3)
        return Error{path,
                     "line " + std::to_string(lineNo) +
                         ": fewer than 3 columns (expected X Y Z R G B [class [instance]])",
                     ErrorKind::Format};
      cols = columnsFromCount(tokens.size());
      haveColumns = true;
    }
    if (comment)
      continue;
    if (tokens.size() != cols.count)
      return Error{path,
                   "line " + std::to_string(lineNo) + ": " + std::to_string(tokens.size()) +
                       " columns where earlier lines have " + std::to_string(cols.count),
                   ErrorKind::Format};
    v.resize(tokens.size());
    const bool parseNone = walk.coloursOnly && walk.coloursDone && *walk.coloursDone;
    for (std::size_t k = 0; k < tokens.size() && !parseNone; ++k) {
      const int ik = static_cast<int>(k);
      const bool colour = ik == cols.r || ik == cols.g || ik == cols.b;
      const bool needed =
          colour || (!walk.coloursOnly && (ik == cols.x || ik == cols.y || ik == cols.z ||
                                           ik == cols.label || ik == cols.score));
      if (!needed)
        continue;
      if (!parseNumber(tokens[k].first, tokens[k].second, v[k])) {
        std::string t(tokens[k].first,
                      std::min<std::ptrdiff_t>(tokens[k].second - tokens[k].first, 24));
        return Error{path, "line " + std::to_string(lineNo) + ": '" + t + "' is not a number",
                     ErrorKind::Format};
      }
    }
    onRow(tokens, v);
    if (pos - lastProgress > (8u << 20)) {
      lastProgress = pos;
      if (isCancelled(progress))
        return Error::cancelled(path);
      reportProgress(progress, walk.progressFrom + walk.progressSpan * double(pos) / double(size),
                     "Reading " + path);
    }
  }
  if (!haveColumns)
    return Error{path, "the file holds no points", ErrorKind::Format};
  return {};
}

}  // namespace

Result<LoadedCloud> readText(const std::string& path, const char* data, std::size_t size,
                             const ReadOptions& options, Progress* progress) {
  // Two walks, so that nothing per point is kept but the cloud itself (peak memory about the
  // file plus the cloud): the first counts the points and finds the colour scale for the whole
  // file (0..1 floats or 0..255), parsing only the colour columns; the second builds the cloud.
  Columns cols;
  std::size_t n = 0;
  double maxColour = 0;
  bool colourHasFraction = false;
  bool scaleKnown = false;  // no colour columns, or a value above 1 (0..255): parse no more
  WalkOptions walk;
  walk.coloursOnly = true;
  walk.coloursDone = &scaleKnown;
  walk.progressSpan = 0.3;
  const Status counted = walkTextRows(
      path, data, size, progress, cols,
      [&](const std::vector<std::pair<const char*, const char*>>&, const std::vector<double>& v) {
        ++n;
        if (cols.r < 0)
          scaleKnown = true;
        if (scaleKnown)
          return;
        for (int c : {cols.r, cols.g, cols.b}) {
          maxColour = std::max(maxColour, v[c]);
          if (v[c] != std::floor(v[c]))
            colourHasFraction = true;
        }
        scaleKnown = maxColour > 1.0;
      },
      walk);
  if (!counted.ok())
    return counted.error();
  const bool unitRange = colourHasFraction && maxColour <= 1.0;

  CloudBuilder builder(path, options, n, cols.score >= 0);
  CloudFileInfo& info = builder.info();
  info.format = CloudFormat::Text;
  info.encoding = "ascii";
  info.fields = cols.names;
  info.pointsInFile = n;
  info.width = n;
  info.hasColour = cols.r >= 0;
  info.hasScores = cols.score >= 0;
  if (cols.label >= 0) {
    info.labelField = cols.names[cols.label];
    builder.requireLabels();
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bool refused = false;
  walk.coloursOnly = false;
  walk.progressFrom = 0.3;
  walk.progressSpan = 0.7;
  const Status built = walkTextRows(
      path, data, size, progress, cols,
      [&](const std::vector<std::pair<const char*, const char*>>&, const std::vector<double>& v) {
        if (refused)
          return;
        Rgb colour{255, 255, 255};
        if (cols.r >= 0)
          colour = {channelFromValue(v[cols.r], unitRange), channelFromValue(v[cols.g], unitRange),
                    channelFromValue(v[cols.b], unitRange)};
        if (!builder.add(static_cast<float>(v[cols.x]), static_cast<float>(v[cols.y]),
                         static_cast<float>(v[cols.z]), colour,
                         cols.label >= 0 ? v[cols.label] : nan,
                         cols.score >= 0 ? static_cast<float>(v[cols.score]) : 0.0f))
          refused = true;
      },
      walk);
  if (!built.ok())
    return built.error();
  if (refused)
    return Error{path, builder.error(), ErrorKind::Format};
  reportProgress(progress, 1.0, "Read " + path);
  return builder.finish();
}

Status writeText(const std::string& path, const LabeledCloud& cloud, const WriteOptions& options) {
  const bool withScores = options.writeScores && cloud.hasScores();
  return writeFileAtomically(path, [&](std::ostream& out) -> std::string {
    out << "//X Y Z R G B label" << (withScores ? " score" : "");
    for (const auto& extra : options.extraFields)
      out << " " << extra.name;
    out << "\n";
    writeAsciiPoints(out, cloud, withScores, false, options.extraFields);
    return {};
  });
}

Status patchTextLabels(const std::string& path, const char* data, std::size_t size,
                       const LabeledCloud& cloud, float scale) {
  // The points as readText sees them; only the class tokens change, every other byte (spacing,
  // number text, header and comment lines) is copied.
  Columns cols;
  LabelFeed feed(path, cloud, scale);
  TokenSplice splice(data, size);
  bool refused = false;
  const Status walked = walkTextRows(
      path, data, size, nullptr, cols,
      [&](const std::vector<std::pair<const char*, const char*>>& tokens,
          const std::vector<double>& v) {
        if (refused || cols.label < 0)
          return;
        bool keep = false;
        uint32_t label = 0;
        if (!feed.next(v[cols.x], v[cols.y], v[cols.z], keep, label)) {
          refused = true;
          return;
        }
        if (keep)
          return;
        const auto& t = tokens[static_cast<std::size_t>(cols.label)];
        const std::string_view old(t.first, static_cast<std::size_t>(t.second - t.first));
        splice.replace(old, labelToken(label, old));
      });
  if (!walked.ok())
    return walked.error();
  if (cols.label < 0)
    return Error{path,
                 "the text cloud has no class column (a header line naming one, or 4 or 7 "
                 "columns and more)",
                 ErrorKind::Unsupported};
  if (Status st = feed.finish(); !st.ok())
    return st;
  return writeFileAtomically(path, splice.finish());
}

}  // namespace peduncle::core::detail
