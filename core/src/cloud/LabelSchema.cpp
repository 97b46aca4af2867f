#include "peduncle/core/cloud/LabelSchema.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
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
      lc.role = c.value("role", std::string());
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

std::shared_ptr<const LabelSchema> LabelSchema::paperShared() {
  return {&instance(), [](const LabelSchema*) {}};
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

ClassRoles ClassRoles::paper(uint32_t target) {
  ClassRoles r;
  r.target = target;
  r.negatives.clear();
  for (uint32_t id : {kPepper, kPeduncle, kOtherPlant})
    if (id != target)
      r.negatives.push_back(id);
  return r;
}

ClassRoles ClassRoles::of(uint32_t target, const std::vector<uint32_t>& negatives,
                          const std::vector<uint32_t>& ignored) {
  ClassRoles r = paper(target);
  if (!negatives.empty())
    r.negatives = negatives;
  r.ignored = ignored;
  r.negatives.erase(std::remove_if(r.negatives.begin(), r.negatives.end(),
                                   [&](uint32_t id) {
                                     return id == target ||
                                            std::find(ignored.begin(), ignored.end(), id) !=
                                                ignored.end();
                                   }),
                    r.negatives.end());
  return r;
}

namespace {

/// Distinct colours for classes a schema gives none (a qualitative palette).
std::array<uint8_t, 3> defaultColour(std::size_t i) {
  static const std::array<std::array<uint8_t, 3>, 10> palette = {{{230, 40, 40},
                                                                  {255, 215, 0},
                                                                  {40, 160, 230},
                                                                  {60, 180, 75},
                                                                  {145, 30, 180},
                                                                  {245, 130, 48},
                                                                  {70, 240, 240},
                                                                  {240, 50, 230},
                                                                  {170, 110, 40},
                                                                  {0, 128, 128}}};
  return palette[i % palette.size()];
}

}  // namespace

Result<LabelSchema> LabelSchema::fromJson(const std::string& text, const std::string& file) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return Error{file, std::string("label schema is not valid JSON: ") + e.what(),
                 ErrorKind::Format};
  }
  const nlohmann::json* list = &json;
  if (json.is_object() && json.contains("classes"))
    list = &json["classes"];
  if (!list->is_array() || list->empty() || list->size() > 4096)
    return Error{file, "label schema: expected a list of 1 to 4096 classes", ErrorKind::Format};
  LabelSchema s;
  std::set<uint32_t> ids;
  std::set<std::string> names;
  std::size_t paletteIndex = 0;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const auto& c = (*list)[i];
    const std::string where = "label schema class " + std::to_string(i + 1);
    if (!c.is_object() || !c.contains("id") || !c.contains("name") ||
        !c["id"].is_number_unsigned() || !c["name"].is_string())
      return Error{file, where + ": needs an \"id\" (a whole number >= 0) and a \"name\"",
                   ErrorKind::Format};
    const auto id = c["id"].get<uint64_t>();
    if (id > 0xffffffffull)
      return Error{file, where + ": id " + std::to_string(id) + " is too large", ErrorKind::Format};
    LabelClass lc;
    lc.id = static_cast<uint32_t>(id);
    lc.name = c["name"].get<std::string>();
    if (lc.name.empty() || lc.name.size() > 64 ||
        lc.name.find_first_of(" ,=\t\n") != std::string::npos)
      return Error{file,
                   where + ": the name must be 1 to 64 characters without spaces, commas or =",
                   ErrorKind::Format};
    if (!ids.insert(lc.id).second || !names.insert(lc.name).second)
      return Error{
          file,
          where + ": id " + std::to_string(lc.id) + " or name '" + lc.name + "' appears twice",
          ErrorKind::Format};
    lc.display = c.contains("display") && c["display"].is_string() ? c["display"].get<std::string>()
                                                                   : lc.name;
    if (!lc.display.empty() && lc.display == lc.name)
      lc.display[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(lc.display[0])));
    if (c.contains("key")) {
      if (!c["key"].is_string() || c["key"].get<std::string>().size() != 1)
        return Error{file, where + ": \"key\" must be one character", ErrorKind::Format};
      lc.key = c["key"].get<std::string>();
    }
    if (c.contains("role")) {
      if (!c["role"].is_string() || c["role"].get<std::string>() != "fruit")
        return Error{file,
                     where +
                         ": \"role\" can only be \"fruit\" (the class the cut pose "
                         "works from)",
                     ErrorKind::Format};
      lc.role = "fruit";
    }
    if (c.contains("colour") || c.contains("color")) {
      const auto& rgb = c.contains("colour") ? c["colour"] : c["color"];
      if (!rgb.is_array() || rgb.size() != 3)
        return Error{file, where + ": \"colour\" must be [r, g, b] with values 0..255",
                     ErrorKind::Format};
      for (int k = 0; k < 3; ++k) {
        if (!rgb[k].is_number_unsigned() || rgb[k].get<uint64_t>() > 255)
          return Error{file, where + ": \"colour\" must be [r, g, b] with values 0..255",
                       ErrorKind::Format};
        lc.colour[k] = static_cast<uint8_t>(rgb[k].get<uint64_t>());
      }
    } else {
      lc.colour = lc.id == kUnlabelled ? std::array<uint8_t, 3>{128, 128, 128}
                                       : defaultColour(paletteIndex++);
    }
    s.m_classes.push_back(lc);
  }
  if (!ids.count(kUnlabelled)) {
    LabelClass none;
    none.id = kUnlabelled;
    none.name = names.count("unlabelled") ? "none" : "unlabelled";
    none.display = "Unlabelled";
    none.colour = {128, 128, 128};
    s.m_classes.insert(s.m_classes.begin(), none);
  }
  // Keys: 0 for unlabelled, then 1..9 for classes that have none, in order.
  std::set<std::string> keys;
  for (const auto& c : s.m_classes)
    if (!c.key.empty())
      keys.insert(c.key);
  for (auto& c : s.m_classes)
    if (c.key.empty()) {
      for (char k = c.id == kUnlabelled ? '0' : '1'; k <= '9'; ++k)
        if (!keys.count(std::string(1, k))) {
          c.key = std::string(1, k);
          keys.insert(c.key);
          break;
        }
    }
  if (std::count_if(s.m_classes.begin(), s.m_classes.end(),
                    [](const LabelClass& c) { return c.role == "fruit"; }) > 1)
    return Error{file, "label schema: only one class can have \"role\": \"fruit\"",
                 ErrorKind::Format};
  s.m_positive = s.m_classes.size() > 1 ? s.m_classes[1].id : kUnlabelled;
  if (s.contains(kPeduncle) && s.nameOf(kPeduncle) == "peduncle")
    s.m_positive = kPeduncle;
  if (json.is_object() && json.contains("positive") && json["positive"].is_number_unsigned() &&
      s.contains(json["positive"].get<uint32_t>()))
    s.m_positive = json["positive"].get<uint32_t>();
  return s;
}

std::string LabelSchema::besideCloud(const std::string& cloudPath) {
  return (std::filesystem::path(cloudPath).parent_path() / "labels.json").string();
}

Result<std::shared_ptr<const LabelSchema>> LabelSchema::forCloud(const std::string& cloudPath) {
  const std::string beside = besideCloud(cloudPath);
  std::error_code ec;
  if (!std::filesystem::exists(beside, ec))
    return paperShared();
  std::ifstream in(beside, std::ios::binary);
  std::ostringstream text;
  if (!in || !(text << in.rdbuf()))
    return Error{beside, "cannot read the label schema", ErrorKind::Io};
  auto schema = fromJson(text.str(), beside);
  if (!schema.ok())
    return schema.error();
  return std::make_shared<const LabelSchema>(std::move(schema).value());
}

LabelSchema LabelSchema::withIds(const std::vector<uint32_t>& ids) const {
  LabelSchema s = *this;
  std::size_t k = m_classes.size();
  for (uint32_t id : ids) {
    if (s.contains(id))
      continue;
    LabelClass c;
    c.id = id;
    c.name = std::to_string(id);
    c.display = std::to_string(id) + " (not in the schema)";
    c.colour = defaultColour(k++);
    c.declared = false;
    s.m_classes.push_back(c);
  }
  return s;
}

std::optional<uint32_t> LabelSchema::fruitId() const {
  for (const auto& c : m_classes)
    if (c.role == "fruit")
      return c.id;
  for (const char* name : {"pepper", "fruit"})
    if (auto id = idForName(name))
      return id;
  return std::nullopt;
}

bool LabelSchema::sameClasses(const LabelSchema& other) const {
  if (m_classes.size() != other.m_classes.size())
    return false;
  for (std::size_t i = 0; i < m_classes.size(); ++i) {
    const auto &a = m_classes[i], &b = other.m_classes[i];
    if (a.id != b.id || a.name != b.name || a.display != b.display || a.key != b.key ||
        a.colour != b.colour || a.declared != b.declared)
      return false;
  }
  return true;
}

Result<ClassRoles> LabelSchema::roles(const std::string& target,
                                      const std::vector<std::string>& ignore) const {
  auto resolve = [&](const std::string& what) -> std::optional<uint32_t> {
    if (auto id = idForName(what))
      return id;
    if (!what.empty() && what.find_first_not_of("0123456789") == std::string::npos &&
        what.size() < 10) {
      const auto id = static_cast<uint32_t>(std::stoul(what));
      if (contains(id))
        return id;
    }
    return std::nullopt;
  };
  ClassRoles r;
  r.negatives.clear();
  if (target.empty()) {
    r.target = m_positive;
  } else if (auto id = resolve(target)) {
    r.target = *id;
  } else {
    return Error{"", "the target class '" + target + "' is not in the schema (" + describe() + ")",
                 ErrorKind::Invalid};
  }
  if (r.target == kUnlabelled)
    return Error{"", "the target class cannot be the unlabelled one (0)", ErrorKind::Invalid};
  for (const auto& name : ignore) {
    auto id = resolve(name);
    if (!id)
      return Error{"", "the ignored class '" + name + "' is not in the schema (" + describe() + ")",
                   ErrorKind::Invalid};
    if (*id == r.target)
      return Error{"", "the class '" + name + "' cannot be both the target and ignored",
                   ErrorKind::Invalid};
    r.ignored.push_back(*id);
  }
  for (const auto& c : m_classes)
    if (c.id != kUnlabelled && c.id != r.target &&
        std::find(r.ignored.begin(), r.ignored.end(), c.id) == r.ignored.end())
      r.negatives.push_back(c.id);
  if (r.negatives.empty())
    return Error{"", "no class is left to be negative (every other class is ignored)",
                 ErrorKind::Invalid};
  return r;
}

bool LabelSchema::isPaper() const {
  const auto& paper = instance();
  if (m_classes.size() != paper.m_classes.size())
    return false;
  for (std::size_t i = 0; i < m_classes.size(); ++i)
    if (m_classes[i].id != paper.m_classes[i].id || m_classes[i].name != paper.m_classes[i].name)
      return false;
  return true;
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

std::map<uint32_t, std::string> LabelSchema::modelNames() const {
  std::map<uint32_t, std::string> out;
  if (isPaper())
    return out;
  for (const auto& c : m_classes)
    if (c.declared)
      out[c.id] = c.name;
  return out;
}

}  // namespace peduncle::core
