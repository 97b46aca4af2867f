#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "peduncle/core/base/Error.h"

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
  /// "fruit" for the class the cut pose works from (the paper's pepper); empty for the others.
  std::string role;
  /// False for an id the cloud holds that its schema does not declare (see withIds): shown by
  /// its number, never merged into a declared class.
  bool declared = true;
};

/// Which classes a detector learns and is scored on: the target is positive, the negatives
/// negative; everything else (0 unlabelled, ignored classes, ids outside the schema) is skipped.
struct ClassRoles {
  uint32_t target = kPeduncle;
  std::vector<uint32_t> negatives{kPepper, kOtherPlant};
  std::vector<uint32_t> ignored;

  /// +1 target, -1 negative, 0 skipped.
  int roleOf(uint32_t label) const {
    if (label == target)
      return 1;
    for (uint32_t n : negatives)
      if (n == label)
        return -1;
    return 0;
  }
  /// The paper's roles with `target` (peduncle or pepper): the other labelled classes negative.
  static ClassRoles paper(uint32_t target = kPeduncle);
  /// `target` with `negatives` (empty: the paper's other classes) minus `ignored`.
  static ClassRoles of(uint32_t target, const std::vector<uint32_t>& negatives,
                       const std::vector<uint32_t>& ignored);
};

class LabelSchema {
 public:
  /// The compiled-in schema (parsed once, thread-safe): the paper's.
  static const LabelSchema& instance();
  /// The same, shared (never freed), for holders of a schema that may be a user's.
  static std::shared_ptr<const LabelSchema> paperShared();
  /// A user's schema from JSON: an object with `classes` (as resources/labels.json) or the
  /// array itself (a manifest's `labels`); each class {"id", "name"[, "display", "colour",
  /// "key"]}. Ids and names must be unique; id 0 is unlabelled (added when missing); colours
  /// and keys are filled in when missing. Errors name `file` and the entry.
  static Result<LabelSchema> fromJson(const std::string& text, const std::string& file);
  /// The `labels.json` beside a cloud (same folder), when there is one.
  static std::string besideCloud(const std::string& cloudPath);
  /// The schema of a standalone cloud: the `labels.json` beside it, else the paper's (shared,
  /// never freed). Errors name the labels.json and the reason.
  static Result<std::shared_ptr<const LabelSchema>> forCloud(const std::string& cloudPath);
  /// This schema with a class for every id in `ids` it does not declare: named by the number,
  /// displayed as "9 (not in the schema)", a colour of its own, no key, `declared` false.
  LabelSchema withIds(const std::vector<uint32_t>& ids) const;

  /// The roles for detecting `target` (a name or an id; empty = the schema's default target)
  /// with `ignore` skipped; every other class but 0 is negative. Errors name the unknown class.
  Result<ClassRoles> roles(const std::string& target, const std::vector<std::string>& ignore) const;

  const std::vector<LabelClass>& classes() const { return m_classes; }
  bool contains(uint32_t id) const;
  /// nullptr when the id is not in the schema.
  const LabelClass* find(uint32_t id) const;
  std::optional<uint32_t> idForName(const std::string& name) const;
  /// The machine name of an id, or the id as text when it is not in the schema.
  std::string nameOf(uint32_t id) const;
  uint32_t positiveId() const { return m_positive; }
  /// The fruit class of the cut pose: the class with "role": "fruit", else one named "pepper"
  /// or "fruit" (the paper's pepper, 1); none when the schema has no such class.
  std::optional<uint32_t> fruitId() const;
  /// The same ids, names, displays, keys and colours (what the GUI shows).
  bool sameClasses(const LabelSchema& other) const;
  /// "0 unlabelled, 1 pepper, 2 peduncle, 3 other" for error messages.
  std::string describe() const;
  /// True for the compiled-in paper schema's classes (ids, names).
  bool isPaper() const;
  /// The declared classes' names by id, as a model file records them; empty for the paper's
  /// schema (whose names every model knows).
  std::map<uint32_t, std::string> modelNames() const;

 private:
  LabelSchema() = default;
  std::vector<LabelClass> m_classes;
  uint32_t m_positive = kPeduncle;
};

}  // namespace peduncle::core
