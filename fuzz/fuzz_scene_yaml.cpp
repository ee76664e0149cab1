// Scene specs (configs/scenes/*.yaml, docs/scene_format.md), as `masa sim --spec` reads them.
// Only rt::ConfigError (naming the file, line and field) is expected.
#include <string>

#include "masa/runtime/agent.hpp"
#include "masa/scenes/sim_scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)masa::scenes::parse_scene_spec(text, "scene.yaml", MASA_SOURCE_DIR);
  } catch (const masa::rt::ConfigError&) {
  }
  return 0;
}
