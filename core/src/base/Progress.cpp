#include "peduncle/core/base/Progress.h"

#include <utility>

namespace peduncle::core {

SubProgress::SubProgress(Progress* parent, double begin, double end, std::string prefix)
    : m_parent(parent),
      m_child(
          [parent, begin, end, prefix = std::move(prefix)](double f, const std::string& m) {
            parent->report(begin + (end - begin) * f, prefix + m);
          },
          parent) {}

}  // namespace peduncle::core
