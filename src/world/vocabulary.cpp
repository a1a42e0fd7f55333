// The world vocabulary: the catalogue's one reader and validity rules, tasks, the data folder.
#include "strata/world/vocabulary.hpp"

#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "strata/logic/engine.hpp"
#include "strata/logic/io.hpp"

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
    c.materials = j.at("materials").get<std::vector<std::string>>();
    c.colors = j.at("colors").get<std::vector<std::string>>();
    c.shapes = j.at("shapes").get<std::vector<std::string>>();
    for (const json& b : j.at("blocks")) {
      Block blk{b.at("id").get<int>(), b.at("constant").get<std::string>(), b.at("material").get<std::string>(),
                b.at("color").get<std::string>(), b.at("shape").get<std::string>()};
      if (blk.id != int(c.blocks.size())) throw WorldError(file, "block ids must be 0, 1, 2, ... in order");
      c.blocks.push_back(std::move(blk));
    }
  } catch (const json::exception& e) {
    throw WorldError(file, std::string("bad catalogue: ") + e.what());
  }
  return c;
}

Catalogue Catalogue::load(const std::string& path) {
  std::string text;
  try {
    text = logic::read_file(path, size_t(64) << 20);  // capped: the catalogue is a few KB
  } catch (const logic::IoError& e) {
    throw WorldError(path, std::string("cannot read: ") + e.what());
  }
  return parse(text, path);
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
