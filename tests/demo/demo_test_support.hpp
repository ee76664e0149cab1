#pragma once
// Random-weight stand-ins for the three trained models the DOACorrection sets load, and the
// `--set` options that point the demo at them.
#include <filesystem>
#include <string>
#include <vector>

namespace masa::test {

struct DemoModels {
  std::filesystem::path demucs, demucsmix, qe;
};
// Writes demucs (H 8), demucsmix (H 8) and qe-small files with random weights into dir.
DemoModels write_random_demo_models(const std::filesystem::path& dir);
// A whole file as a string (empty when it cannot be read).
std::string read_text(const std::filesystem::path& p);

// --set demucs.model=… --set demucsmix.model=… --set onlinesqa.model=…
std::vector<std::string> model_overrides(const DemoModels& m);

}  // namespace masa::test
