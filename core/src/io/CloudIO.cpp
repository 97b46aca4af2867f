#include "peduncle/core/io/CloudIO.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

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
        return detail::readPly(path, data, size, options, progress);
      case CloudFormat::Pcd:
        return detail::readPcd(path, data, size, options, progress);
      default:
        return detail::readText(path, data, size, options, progress);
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
