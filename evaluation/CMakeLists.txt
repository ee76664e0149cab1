# Scoring: every metric of one file pair (`masa metrics`), runs of sets on a scene scored against
# its truth (`masa eval`, the demo's table beside the paper's) and the DOA-correction protocol
# (`masa doa-protocol`). PESQ's external cross-check runs through libs/subprocess.
find_package(Threads REQUIRED)  # the protocol's workers
masa_library(evaluation
  SOURCES src/scene_eval.cpp src/metric_report.cpp src/segmented_scoring.cpp src/pesq_backend.cpp
          src/paper_comparison.cpp src/doa_protocol.cpp
  DEPS masa::metrics masa::runtime masa::audio_io nlohmann_json::nlohmann_json
  PRIVATE_DEPS masa::offline masa::scene_truth masa::core masa::dsp masa::subprocess Threads::Threads)
