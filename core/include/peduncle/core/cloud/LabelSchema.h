#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace peduncle::core {

/// Label ids. The schema itself (names, colours, keys) comes from resources/labels.json,
/// compiled into the library.
enum LabelId : uint32_t {
  kUnlabelled = 0,
  kPepper = 1,
  kPeduncle = 2,
  kOtherPlant = 3,
};

struct LabelClass {
  uint32_t id = 0;
  std::string name;     ///< machine name, e.g. "peduncle" (JSON keys, CSV)
  std::string display;  ///< human name, e.g. "Peduncle"
  std::string key;      ///< keyboard shortcut in the GUI
  std::array<uint8_t, 3> colour{};
};

class LabelSchema {
 public:
  /// The compiled-in schema (parsed once, thread-safe).
  static const LabelSchema& instance();

  const std::vector<LabelClass>& classes() const { return m_classes; }
  bool contains(uint32_t id) const;
  /// nullptr when the id is not in the schema.
  const LabelClass* find(uint32_t id) const;
  std::optional<uint32_t> idForName(const std::string& name) const;
  /// The machine name of an id, or the id as text when it is not in the schema.
  std::string nameOf(uint32_t id) const;
  uint32_t positiveId() const { return m_positive; }
  /// "0 unlabelled, 1 pepper, 2 peduncle, 3 other" for error messages.
  std::string describe() const;

 private:
  LabelSchema() = default;
  std::vector<LabelClass> m_classes;
  uint32_t m_positive = kPeduncle;
};

}  // namespace peduncle::core
