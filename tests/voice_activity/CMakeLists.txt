masa_test(test_voice_activity
  SOURCES test_voice_activity_detector.cpp
  DEPS masa::voice_activity masa::speech_corpus
  LABELS unit TIMEOUT 60)
