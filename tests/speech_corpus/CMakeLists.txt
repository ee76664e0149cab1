masa_test(test_speech_corpus
  SOURCES test_speech_corpus.cpp
  DEPS masa::speech_corpus
  LABELS unit)
# Tests that decode the real installed voices share one cache under the build folder.
target_compile_definitions(test_speech_corpus PRIVATE MASA_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
masa_test(test_speech_corpus_all_voices
  SOURCES test_speech_corpus_all_voices.cpp
  DEPS masa::speech_corpus
  LABELS slow
  TIMEOUT 300)
target_compile_definitions(test_speech_corpus_all_voices PRIVATE MASA_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
