// The task folder a command works on.
#include "task.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

namespace strata::cli {

namespace fs = std::filesystem;

namespace {

std::optional<std::string> given_folder(const Args& a) {
  if (a.has("task") && a.has("world")) throw UsageError("give --task DIR or --world DIR (its older name), not both");
  if (auto t = a.get("task")) return *t;
  if (auto w = a.get("world")) return *w;
  return std::nullopt;
}

}  // namespace

std::string task_folder(const Args& a) {
  if (auto d = given_folder(a)) {
    std::error_code ec;
    if (!fs::is_directory(*d, ec)) throw UsageError("--task: " + *d + " is not a folder (a task folder holds task.json)");
    if (!fs::exists(fs::path(*d) / "task.json", ec))
      throw UsageError("--task: " + *d + " holds no task.json (see docs/tasks.md)");
    return *d;
  }
  return a.get_or("data", world::default_data_dir()) + "/block_assembly";
}

std::string perceivable_task_folder(const Args& a) {
  const std::string dir = task_folder(a);
  const std::string path = dir + "/catalogue.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return dir;  // (the reader names the missing file)
  const world::Catalogue cat = world::Catalogue::load(path);
  std::string missing;
  for (auto [name, how] : {std::pair<const std::string*, const char*>{&cat.colour_attribute, "colour"},
                           {&cat.texture_attribute, "texture"},
                           {&cat.outline_attribute, "outline"}})
    if (name->empty()) missing += std::string(missing.empty() ? "" : ", ") + how;
  if (!missing.empty())
    throw std::runtime_error(path + ": perception needs one attribute drawn as each of colour, texture and outline "
                             "(\"drawn_as\", docs/tasks.md), and none is drawn as " + missing +
                             "; without images the task runs through train, experiment and plan with weighted atoms");
  return dir;
}

const domain::World& task_world(const Args& a) {
  static std::mutex mu;
  static std::map<std::string, std::unique_ptr<domain::World>> loaded;
  const bool embedded = !given_folder(a) && !a.has("data");
  const auto stages = a.get("stages");
  if (embedded && !stages) return domain::embedded_world();
  const std::string dir = embedded ? std::string() : task_folder(a);
  std::lock_guard<std::mutex> lock(mu);
  auto& base = loaded[dir];
  if (!base) base = std::make_unique<domain::World>(embedded ? domain::embedded_world() : domain::load_world(dir));
  if (!stages) return *base;
  // --stages FILE: the same task with another stage list.
  auto& w = loaded[dir + "\n--stages " + *stages];
  if (!w) w = std::make_unique<domain::World>(domain::with_stages(*base, *stages));
  return *w;
}

}  // namespace strata::cli
