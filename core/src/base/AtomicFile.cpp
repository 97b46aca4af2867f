#include "peduncle/core/base/AtomicFile.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

namespace peduncle::core {

namespace {

std::string temporaryNameFor(const std::filesystem::path& target) {
  std::random_device rd;
  char suffix[32];
  std::snprintf(suffix, sizeof(suffix), ".%08x.tmp", rd());
  std::filesystem::path tmp = target;
  tmp += suffix;
  // Hidden in the same folder so rename() stays on one filesystem.
  return (tmp.parent_path() / ("." + tmp.filename().string())).string();
}

bool syncFile(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return false;
  bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

Status writeFileAtomically(const std::string& path,
                           const std::function<std::string(std::ostream&)>& writer) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  fs::path folder = target.parent_path();
  if (folder.empty())
    folder = ".";
  if (!fs::is_directory(folder, ec))
    return Error{path, "cannot write: folder '" + folder.string() + "' does not exist",
                 ErrorKind::Io};
  if (fs::is_directory(target, ec))
    return Error{path, "cannot write: is a directory", ErrorKind::Io};

  const std::string tmp = temporaryNameFor(target);
  std::string reason;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      return Error{path, std::string("cannot create temporary file: ") + std::strerror(errno),
                   ErrorKind::Io};
    try {
      reason = writer(out);
    } catch (const std::exception& e) {
      reason = e.what();
    }
    out.flush();
    if (reason.empty() && !out)
      reason = std::string("write failed: ") + std::strerror(errno);
  }
  if (reason.empty() && !syncFile(tmp))
    reason = "cannot sync the temporary file to disk";
  if (reason.empty() && std::rename(tmp.c_str(), path.c_str()) != 0)
    reason = std::string("cannot rename the temporary file into place: ") + std::strerror(errno);
  if (!reason.empty()) {
    fs::remove(tmp, ec);
    return Error{path, reason, ErrorKind::Io};
  }
  return {};
}

Status writeFileAtomically(const std::string& path, const std::string& contents) {
  return writeFileAtomically(path, [&](std::ostream& out) -> std::string {
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    return {};
  });
}

}  // namespace peduncle::core
