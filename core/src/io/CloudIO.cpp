#include "peduncle/core/io/CloudIO.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>

#include "FormatCommon.h"
#include "MappedFile.h"

namespace peduncle::core {

CloudFormat formatFromExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply")
    return CloudFormat::Ply;
  if (ext == ".pcd")
    return CloudFormat::Pcd;
  if (ext == ".xyz" || ext == ".txt" || ext == ".pts" || ext == ".asc")
    return CloudFormat::Text;
  return CloudFormat::Unknown;
}

const char* formatName(CloudFormat format) {
  switch (format) {
    case CloudFormat::Ply:
      return "PLY";
    case CloudFormat::Pcd:
      return "PCD";
    case CloudFormat::Text:
      return "text";
    case CloudFormat::Unknown:
      break;
  }
  return "unknown";
}

namespace {

struct InputScales {
  std::mutex mutex;
  std::map<std::string, double> byPath;
  double fallback = 1.0;
};

InputScales& inputScales() {
  static InputScales scales;
  return scales;
}

std::string scaleKey(const std::string& path) {
  std::error_code ec;
  auto absolute = std::filesystem::absolute(path, ec);
  return (ec ? std::filesystem::path(path) : absolute).lexically_normal().string();
}

/// Multiplies positions and the sensor origin by the scale the options or the registry give.
Result<LoadedCloud> applyScale(const std::string& path, const ReadOptions& options,
                               Result<LoadedCloud> loaded) {
  if (!loaded.ok())
    return loaded;
  const double scale = options.scale != 0.0 ? options.scale : inputScaleFor(path);
  if (!validInputScale(scale))
    return Error{path,
                 "scale " + std::to_string(scale) + " is not a factor above 0 and at most 1e6",
                 ErrorKind::Invalid};
  if (scale == 1.0)
    return loaded;
  LoadedCloud& l = loaded.value();
  const float s = static_cast<float>(scale);
  for (auto& p : l.cloud.positions())
    p *= s;
  SensorPose pose = l.cloud.sensorPose();
  pose.origin *= s;
  l.cloud.setSensorPose(pose);
  l.info.scale = scale;
  return loaded;
}

}  // namespace

bool validInputScale(double scale) {
  return std::isfinite(scale) && scale > 0.0 && scale <= 1e6;
}

void setInputScale(const std::string& path, double scale) {
  auto& s = inputScales();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.byPath[scaleKey(path)] = scale;
}

void setDefaultInputScale(double scale) {
  auto& s = inputScales();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.fallback = scale;
}

double inputScaleFor(const std::string& path) {
  const std::string key = scaleKey(path);
  auto& s = inputScales();
  std::lock_guard<std::mutex> lock(s.mutex);
  auto it = s.byPath.find(key);
  return it != s.byPath.end() ? it->second : s.fallback;
}

void clearInputScales() {
  auto& s = inputScales();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.byPath.clear();
  s.fallback = 1.0;
}

Result<LoadedCloud> readCloud(const std::string& path, const ReadOptions& options,
                              Progress* progress) {
  detail::MappedFile file;
  if (std::string reason = file.open(path); !reason.empty())
    return Error{path, reason, ErrorKind::Io};
  if (file.size() == 0)
    return Error{path, "the file is empty", ErrorKind::Format};
  reportProgress(progress, 0.0, "Reading " + path);

  const char* data = file.data();
  const std::size_t size = file.size();
  const CloudFormat byExtension = formatFromExtension(path);
  CloudFormat format = CloudFormat::Unknown;
  if (detail::looksLikePly(data, size))
    format = CloudFormat::Ply;
  else if (detail::looksLikePcd(data, size))
    format = CloudFormat::Pcd;
  else if (byExtension == CloudFormat::Text)
    format = CloudFormat::Text;

  if (format == CloudFormat::Unknown) {
    if (byExtension == CloudFormat::Ply)
      return Error{path, "not a PLY file (no 'ply' magic line)", ErrorKind::Format};
    if (byExtension == CloudFormat::Pcd)
      return Error{path, "not a PCD file (no VERSION or FIELDS header)", ErrorKind::Format};
    return Error{path, "unknown cloud format (expected PLY, PCD, or a .xyz/.txt text cloud)",
                 ErrorKind::Format};
  }
  try {
    switch (format) {
      case CloudFormat::Ply:
        return applyScale(path, options, detail::readPly(path, data, size, options, progress));
      case CloudFormat::Pcd:
        return applyScale(path, options, detail::readPcd(path, data, size, options, progress));
      default:
        return applyScale(path, options, detail::readText(path, data, size, options, progress));
    }
  } catch (const std::bad_alloc&) {
    return Error{path, "not enough memory to load the cloud", ErrorKind::Internal};
  } catch (const std::exception& e) {
    return Error{path, std::string("cannot read: ") + e.what(), ErrorKind::Io};
  }
}

Status writeCloud(const std::string& path, const LabeledCloud& cloud, const WriteOptions& options) {
  CloudFormat format = options.format;
  if (format == CloudFormat::Unknown)
    format = formatFromExtension(path);
  try {
    switch (format) {
      case CloudFormat::Ply:
        return detail::writePly(path, cloud, options);
      case CloudFormat::Pcd:
        return detail::writePcd(path, cloud, options);
      case CloudFormat::Text:
        return detail::writeText(path, cloud, options);
      case CloudFormat::Unknown:
        break;
    }
  } catch (const std::exception& e) {
    return Error{path, std::string("cannot write: ") + e.what(), ErrorKind::Io};
  }
  return Error{path, "cannot tell the output format from the extension (use .ply, .pcd or .xyz)",
               ErrorKind::Invalid};
}

}  // namespace peduncle::core
