#pragma once
// Random-weight stand-ins for the trained models the paper's sets load (lstmmask, lstmmaskmix,
// qe-small; demucs and demucsmix for the sets that keep Demucs), and the `--set` options that
// point the demo at them.
#include <filesystem>
#include <string>
#include <vector>

namespace masa::test {

struct DemoModels {
  std::filesystem::path demucs, demucsmix, qe, lstmmask, lstmmaskmix;
};
// Writes demucs (H 8), demucsmix (H 8), lstmmask and lstmmaskmix (H 16) and qe-small files with
// random weights into dir.
DemoModels write_random_demo_models(const std::filesystem::path& dir);
// A whole file as a string (empty when it cannot be read).
std::string read_text(const std::filesystem::path& p);

// --set lstmmask.model=… --set lstmmaskmix.model=… --set onlinesqa.model=… (the paper's sets)
std::vector<std::string> model_overrides(const DemoModels& m);

}  // namespace masa::test
