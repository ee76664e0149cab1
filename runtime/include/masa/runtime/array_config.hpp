#pragma once
// Arrays as YAML (configs/arrays/*.yaml):
//
//   name: aira3
//   speed_of_sound: 343.0     # optional
//   mics:
//     - [0.0, 0.0, 0.0]       # x, y[, z] in metres; mic0 is the phase reference
//     - [0.0, -0.18]
//     - [-0.156, -0.09]
#include <filesystem>
#include <string>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"

namespace masa::rt {

// By name (data_dir/configs/arrays/NAME.yaml) or path; validated. Throws ConfigError naming
// the file and field.
ArrayGeometry load_array(const std::string& name_or_path, const std::filesystem::path& data_dir);
ArrayGeometry parse_array(const std::string& yaml_text, const std::string& source);
std::vector<std::string> available_arrays(const std::filesystem::path& data_dir);

// Where configs/ and models/ are: $MASA_DATA_DIR, else the source tree the binary was built from.
std::filesystem::path default_data_dir();

}  // namespace masa::rt
