#pragma once

#include <cstddef>
#include <string>

namespace peduncle::core::detail {

/// A read-only memory map of a whole file (empty files map to size 0).
class MappedFile {
 public:
  MappedFile() = default;
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  /// Returns an empty string on success, else the reason (missing, a directory, unreadable).
  std::string open(const std::string& path);

  const char* data() const { return m_data; }
  std::size_t size() const { return m_size; }

 private:
  const char* m_data = nullptr;
  std::size_t m_size = 0;
  void* m_map = nullptr;
};

}  // namespace peduncle::core::detail
