// Set files (configs/sets/*.yaml). Only rt::ConfigError (naming the file) is expected.
#include "fuzz_input.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/runtime/set_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = masa::fuzz::input_file(data, size, ".yaml");
  try {
    (void)masa::rt::load_set(path.string(), MASA_SOURCE_DIR);
  } catch (const masa::rt::ConfigError&) {
  }
  return 0;
}
