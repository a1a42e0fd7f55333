// The world vocabulary: the catalogue's one reader and validity rules, tasks, the data folder.
#include "strata/world/vocabulary.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "strata/world/task.hpp"

namespace strata::world {

Catalogue Catalogue::parse(std::string_view text, const std::string& file) {
  using nlohmann::json;
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw WorldError(file, std::string("malformed JSON: ") + e.what());
  }
  Catalogue c;
  try {
    if (j.contains("attributes")) {
      for (const json& a : j.at("attributes")) {
        Attribute at;
        at.name = a.at("name").get<std::string>();
        at.values = a.at("values").get<std::vector<std::string>>();
        if (a.contains("withheld_for_distractors")) at.withheld_for_distractors = a.at("withheld_for_distractors").get<bool>();
        if (a.contains("drawn_as")) {
          at.drawn_as = a.at("drawn_as").get<std::string>();
          if (at.drawn_as != "colour" && at.drawn_as != "texture" && at.drawn_as != "outline" && at.drawn_as != "")
            throw WorldError(file, "attribute \"" + at.name + "\": drawn_as must be colour, texture, outline or \"\"");
        } else {
          at.drawn_as = at.name == "color" ? "colour" : at.name == "material" ? "texture" : at.name == "shape" ? "outline" : "";
        }
        if (a.contains("patterns")) {
          at.patterns = a.at("patterns").get<std::vector<std::string>>();
          if (at.patterns.size() != at.values.size())
            throw WorldError(file, "attribute \"" + at.name + "\": patterns needs one pattern per value");
        }
        if (at.name.empty() || at.name == "id" || at.name == "constant")
          throw WorldError(file, "bad attribute name \"" + at.name + "\"");
        if (c.attribute(at.name) >= 0) throw WorldError(file, "attribute \"" + at.name + "\" twice");
        c.attributes.push_back(std::move(at));
      }
    } else {
      c.attributes = {{"color", j.at("colors").get<std::vector<std::string>>(), false, "colour", {}},
                      {"shape", j.at("shapes").get<std::vector<std::string>>(), false, "outline", {}},
                      {"material", j.at("materials").get<std::vector<std::string>>(), true, "texture", {}}};
    }
    for (Attribute& a : c.attributes) {
      if (a.patterns.empty()) a.patterns = a.values;
      std::string* slot = a.drawn_as == "colour" ? &c.colour_attribute : a.drawn_as == "texture" ? &c.texture_attribute
                          : a.drawn_as == "outline" ? &c.outline_attribute : nullptr;
      if (!slot) continue;
      if (!slot->empty()) throw WorldError(file, "attributes \"" + *slot + "\" and \"" + a.name + "\" are both drawn as " + a.drawn_as);
      *slot = a.name;
      (a.drawn_as == "colour" ? c.colors : a.drawn_as == "texture" ? c.materials : c.shapes) = a.values;
    }
    for (const json& b : j.at("blocks")) {
      Block blk;
      blk.id = b.at("id").get<int>();
      blk.constant = b.at("constant").get<std::string>();
      if (blk.id != int(c.blocks.size())) throw WorldError(file, "block ids must be 0, 1, 2, ... in order");
      for (const Attribute& a : c.attributes) {
        std::string v = b.at(a.name).get<std::string>();
        if (std::find(a.values.begin(), a.values.end(), v) == a.values.end())
          throw WorldError(file, "block " + std::to_string(blk.id) + ": " + a.name + " \"" + v + "\" is not one of the attribute's values");
        if (a.drawn_as == "texture") blk.material = v;
        if (a.drawn_as == "colour") blk.color = v;
        if (a.drawn_as == "outline") blk.shape = v;
        blk.values.push_back(std::move(v));
      }
      c.blocks.push_back(std::move(blk));
    }
  } catch (const json::exception& e) {
    throw WorldError(file, std::string("bad catalogue: ") + e.what());
  }
  return c;
}

Catalogue Catalogue::load(const std::string& path) {
  return parse(read_task_file(path), path);  // capped: the catalogue is a few KB
}

const Block& Catalogue::at(int id) const {
  if (const Block* b = find(id)) return *b;
  throw WorldError("", "catalogue: no block with id " + std::to_string(id));
}

const Block* Catalogue::find(int id) const {
  return id >= 0 && size_t(id) < blocks.size() ? &blocks[size_t(id)] : nullptr;
}

int Catalogue::index_of(int attr, const std::string& value) const {
  const auto& v = attr == 0 ? colors : attr == 1 ? materials : shapes;
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] == value) return int(i);
  return -1;
}

int Catalogue::attribute(const std::string& name) const {
  for (size_t i = 0; i < attributes.size(); ++i)
    if (attributes[i].name == name) return int(i);
  return -1;
}

const std::string& Catalogue::value(const Block& b, const std::string& name) const {
  int i = attribute(name);
  if (i < 0 || size_t(i) >= b.values.size()) throw WorldError("", "catalogue: no attribute \"" + name + "\"");
  return b.values[size_t(i)];
}

namespace {
const std::string& pattern_of(const Catalogue& c, const std::string& attr, const std::string& value) {
  int i = c.attribute(attr);
  if (i >= 0) {
    const Attribute& a = c.attributes[size_t(i)];
    for (size_t k = 0; k < a.values.size(); ++k)
      if (a.values[k] == value) return a.patterns[k];
  }
  return value;
}
}  // namespace

const std::string& Catalogue::texture_pattern(const std::string& value) const { return pattern_of(*this, texture_attribute, value); }
const std::string& Catalogue::outline_pattern(const std::string& value) const { return pattern_of(*this, outline_attribute, value); }

bool Task::is_distractor(int id) const {
  for (int d : distractors)
    if (d == id) return true;
  return false;
}

const Task::LookAlike* Task::lookalike(int id) const {
  for (const LookAlike& l : lookalikes)
    if (l.id == id) return &l;
  return nullptr;
}

const Task::Marker* Task::marker(const std::string& site) const {
  for (const Marker& m : markers)
    if (m.site == site) return &m;
  return nullptr;
}

std::string default_data_dir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("STRATA_DATA"); env && *env) return env;
  for (const char* dir : {STRATA_INSTALL_DATA_DIR, STRATA_SOURCE_DATA_DIR}) {
    std::error_code ec;
    const fs::path ba = fs::path(dir) / "block_assembly";
    if (fs::exists(ba / "bk.pl", ec) && fs::exists(ba / "world.json", ec)) return dir;
  }
  return STRATA_SOURCE_DATA_DIR;
}

}  // namespace strata::world
