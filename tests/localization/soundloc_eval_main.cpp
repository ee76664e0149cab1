// soundloc_eval: scores soundloc on scene directories written by `masa sim`.
//   soundloc_eval SCENE [--set SET] [--param soundloc.P=V ...] [--mask F1,F2,...] [--from S]
// --from < 0 scores the last -S seconds. Prints one JSON object per scene.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "scene_eval.hpp"

int main(int argc, char** argv) {
  std::vector<masa::test::SceneEvalRequest> reqs;
  masa::test::SceneEvalRequest base;
  std::vector<std::string> scenes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << "usage: soundloc_eval SCENE... [--set SET] [--param soundloc.P=V] [--mask F1,F2,...] [--from S] [--detect DEG]\n";
      return 0;
    } else if (a == "--set") {
      base.set = next();
    } else if (a == "--param") {
      base.overrides.push_back(next());
    } else if (a == "--mask") {
      std::stringstream ss(next());
      std::string f;
      while (std::getline(ss, f, ',')) base.mask_hz.push_back(std::stof(f));
    } else if (a == "--from") {
      base.from_s = std::stod(next());
    } else if (a == "--detect") {
      base.detect_deg = std::stod(next());
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    } else {
      scenes.push_back(a);
    }
  }
  if (scenes.empty()) {
    std::cerr << "usage: soundloc_eval SCENE... (see --help)\n";
    return 2;
  }
  for (const auto& s : scenes) {
    auto r = base;
    r.scene = s;
    try {
      auto res = masa::test::evaluate_scene(r);
      auto j = res.to_json();
      j["scene"] = s;
      std::cout << j.dump() << std::endl;
    } catch (const std::exception& e) {
      std::cerr << s << ": " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
