// json_fuzz.cpp — libFuzzer target: the JSON files a user gives perception and a task folder's
// task.json. The first byte picks the reader (calibration, catalogue, world, camera, task.json
// whose layout file is the same text); the rest is the file's text (written to a
// temporary file for the readers that take a path). Only PerceptionError and (from the catalogue,
// the world vocabulary's reader) world::WorldError may escape: the JSON library's own exceptions
// the readers must turn into those -- so none here.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "strata/perception/calibrate.hpp"
#include "strata/perception/world.hpp"
#include "strata/world/task.hpp"

using namespace strata;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  static const std::string path = "/tmp/strata_json_fuzz." + std::to_string(::getpid()) + ".json";
  try {
    switch (data[0] % 5) {
      case 0: (void)perception::Calibration::from_json(text, "calibration.json"); break;
      case 4: (void)world::TaskSpec::parse(text, "task.json", [&](const std::string&) { return text; }); break;
      default: {
        std::FILE* f = std::fopen(path.c_str(), "wb");
        if (!f) return 0;
        std::fwrite(text.data(), 1, text.size(), f);
        std::fclose(f);
        if (data[0] % 4 == 1) (void)perception::Catalogue::load(path);
        else if (data[0] % 4 == 2) (void)perception::Table::load(path);
        else (void)perception::load_camera(path);
      }
    }
  } catch (const perception::PerceptionError&) {
  } catch (const world::WorldError&) {
  }
  return 0;
}
