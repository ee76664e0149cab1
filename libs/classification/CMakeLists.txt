# Urban-sound classification for freqselect: MFCC features (librosa's defaults), an RBF C-SVC
# through libsvm (Debian libsvm-dev), the class spectra's dominant peaks.
find_library(MASA_LIBSVM svm REQUIRED)
find_path(MASA_LIBSVM_INCLUDE libsvm/svm.h REQUIRED)
masa_library(classification
  SOURCES src/audio_to_mfcc.cpp src/urban_classifier.cpp src/libsvm_model_check.cpp src/spectrum_to_peaks.cpp
  DEPS masa::core masa::dsp
  PRIVATE_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json ${MASA_LIBSVM})
target_include_directories(masa_classification PRIVATE "${MASA_LIBSVM_INCLUDE}")
# The seeded training set (synthesized urban sounds + corpus speech in synthetic rooms); only
# `masa train-urban` and the tests link it, never the agent.
masa_library(urban_training
  SOURCES src/urban_training_set.cpp
  DEPS masa::classification masa::urban_sounds masa::speech_corpus
  PRIVATE_DEPS masa::dsp)
