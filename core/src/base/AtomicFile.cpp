#include "peduncle/core/base/AtomicFile.h"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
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

/// Whether `name` is one of temporaryNameFor(target)'s names: "." + target + ".XXXXXXXX.tmp".
bool isTemporaryNameOf(const std::string& name, const std::string& target) {
  const std::string prefix = "." + target + ".";
  if (name.size() != prefix.size() + 12 || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - 4, 4, ".tmp") != 0)
    return false;
  for (std::size_t i = prefix.size(); i < prefix.size() + 8; ++i)
    if (!std::isxdigit(static_cast<unsigned char>(name[i])))
      return false;
  return true;
}

/// Removes the temporary files killed writes of `target` left in `folder` (see the header).
void removeStaleTemporaries(const std::filesystem::path& folder,
                            const std::filesystem::path& target) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto cutoff =
      fs::file_time_type::clock::now() - std::chrono::minutes(kStaleTemporaryMinutes);
  const std::string name = target.filename().string();
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    if (!isTemporaryNameOf(entry, name) || !it->is_regular_file(ec))
      continue;
    const auto modified = fs::last_write_time(it->path(), ec);
    if (!ec && modified < cutoff)
      fs::remove(it->path(), ec);
  }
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

  removeStaleTemporaries(folder, target);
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
