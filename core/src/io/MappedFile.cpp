#include "MappedFile.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace peduncle::core::detail {

MappedFile::~MappedFile() {
  if (m_map)
    munmap(m_map, m_size);
}

std::string MappedFile::open(const std::string& path) {
  // O_NONBLOCK: opening a FIFO (or a device) must not wait for a writer; it is refused below.
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    if (errno == ENOENT)
      return "no such file";
    return std::string("cannot open: ") + std::strerror(errno);
  }
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    std::string reason = std::string("cannot stat: ") + std::strerror(errno);
    ::close(fd);
    return reason;
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return "is a directory, not a cloud file";
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return "is not a regular file";
  }
  m_size = static_cast<std::size_t>(st.st_size);
  if (m_size == 0) {
    ::close(fd);
    return {};
  }
  void* map = mmap(nullptr, m_size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) {
    m_size = 0;
    return std::string("cannot map file: ") + std::strerror(errno);
  }
  madvise(map, m_size, MADV_SEQUENTIAL);
  m_map = map;
  m_data = static_cast<const char*>(map);
  return {};
}

}  // namespace peduncle::core::detail
