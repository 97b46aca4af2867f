#include "peduncle/core/cloud/LabelSchema.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace peduncle::core {

namespace detail {
extern const char* const kLabelSchemaJson;
}

const LabelSchema& LabelSchema::instance() {
  static const LabelSchema schema = [] {
    LabelSchema s;
    // The JSON is compiled in from resources/labels.json; a malformed file is a build defect,
    // caught by the unit tests, so failing loudly here is right.
    const auto json = nlohmann::json::parse(detail::kLabelSchemaJson);
    for (const auto& c : json.at("classes")) {
      LabelClass lc;
      lc.id = c.at("id").get<uint32_t>();
      lc.name = c.at("name").get<std::string>();
      lc.display = c.at("display").get<std::string>();
      lc.key = c.at("key").get<std::string>();
      const auto& rgb = c.at("colour");
      for (int i = 0; i < 3; ++i)
        lc.colour[i] = rgb.at(i).get<uint8_t>();
      s.m_classes.push_back(lc);
    }
    s.m_positive = json.value("positive", static_cast<uint32_t>(kPeduncle));
    return s;
  }();
  return schema;
}

const LabelClass* LabelSchema::find(uint32_t id) const {
  for (const auto& c : m_classes)
    if (c.id == id)
      return &c;
  return nullptr;
}

bool LabelSchema::contains(uint32_t id) const {
  return find(id) != nullptr;
}

std::optional<uint32_t> LabelSchema::idForName(const std::string& name) const {
  for (const auto& c : m_classes)
    if (c.name == name)
      return c.id;
  return std::nullopt;
}

std::string LabelSchema::nameOf(uint32_t id) const {
  const LabelClass* c = find(id);
  return c ? c->name : std::to_string(id);
}

std::string LabelSchema::describe() const {
  std::string out;
  for (const auto& c : m_classes) {
    if (!out.empty())
      out += ", ";
    out += std::to_string(c.id) + " " + c.name;
  }
  return out;
}

}  // namespace peduncle::core
