# Voice activity from WebRTC's audio processing module (Debian libwebrtc-audio-processing-dev),
# through its public VoiceDetection interface (docs/quality_estimation.md §5).
pkg_check_modules(WEBRTC_APM REQUIRED IMPORTED_TARGET webrtc-audio-processing)
masa_library(voice_activity SOURCES src/voice_activity_detector.cpp PRIVATE_DEPS PkgConfig::WEBRTC_APM)
