#include "masa/voice_activity/voice_activity_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <webrtc/modules/audio_processing/include/audio_processing.h>
#include <webrtc/modules/interface/module_common_types.h>

namespace masa::vad {
namespace {

webrtc::VoiceDetection::Likelihood to_webrtc(Likelihood l) {
  switch (l) {
    case Likelihood::very_low: return webrtc::VoiceDetection::kVeryLowLikelihood;
    case Likelihood::low: return webrtc::VoiceDetection::kLowLikelihood;
    case Likelihood::moderate: return webrtc::VoiceDetection::kModerateLikelihood;
    case Likelihood::high: return webrtc::VoiceDetection::kHighLikelihood;
  }
  return webrtc::VoiceDetection::kLowLikelihood;
}

int16_t to_pcm16(float x) {
  if (!std::isfinite(x)) return 0;
  const float s = std::clamp(x, -1.0f, 1.0f) * 32767.0f;
  return static_cast<int16_t>(std::lrint(s));
}

}  // namespace

Likelihood likelihood_from_string(const std::string& name) {
  for (Likelihood l : {Likelihood::very_low, Likelihood::low, Likelihood::moderate, Likelihood::high}) {
    if (name == to_string(l)) return l;
  }
  throw std::invalid_argument("voice activity likelihood '" + name + "': expected very_low, low, moderate or high");
}

const char* to_string(Likelihood l) {
  switch (l) {
    case Likelihood::very_low: return "very_low";
    case Likelihood::low: return "low";
    case Likelihood::moderate: return "moderate";
    case Likelihood::high: return "high";
  }
  return "low";
}

struct VoiceActivityDetector::Impl {
  struct ApmDeleter {
    void operator()(webrtc::AudioProcessing* p) const { delete p; }
  };
  std::unique_ptr<webrtc::AudioProcessing, ApmDeleter> apm;
  webrtc::AudioFrame frame;  // not copyable; holds a 3840-sample buffer

  void setup(const VoiceActivityParams& p, int samples) {
    apm.reset(webrtc::AudioProcessing::Create());
    if (!apm) throw std::runtime_error("WebRTC AudioProcessing::Create failed");
    auto* vd = apm->voice_detection();
    if (vd->Enable(true) != webrtc::AudioProcessing::kNoError) {
      throw std::runtime_error("WebRTC voice detection could not be enabled");
    }
    if (vd->set_likelihood(to_webrtc(p.likelihood)) != webrtc::AudioProcessing::kNoError) {
      throw std::runtime_error(std::string("WebRTC voice detection refused likelihood ") + to_string(p.likelihood));
    }
    frame.sample_rate_hz_ = p.sample_rate;
    frame.num_channels_ = 1;
    frame.samples_per_channel_ = static_cast<size_t>(samples);
  }
};

VoiceActivityDetector::VoiceActivityDetector() = default;
VoiceActivityDetector::~VoiceActivityDetector() = default;
VoiceActivityDetector::VoiceActivityDetector(VoiceActivityDetector&&) noexcept = default;
VoiceActivityDetector& VoiceActivityDetector::operator=(VoiceActivityDetector&&) noexcept = default;

void VoiceActivityDetector::configure(const VoiceActivityParams& params) {
  const int r = params.sample_rate;
  if (r != 8000 && r != 16000 && r != 32000 && r != 48000) {
    throw std::invalid_argument("voice activity sample_rate " + std::to_string(r) +
                                " Hz: WebRTC's voice detection takes 8000, 16000, 32000 or 48000 Hz");
  }
  if (params.frame_ms != 10) {
    throw std::invalid_argument("voice activity frame_ms " + std::to_string(params.frame_ms) +
                                ": WebRTC's audio processing module takes 10 ms frames only");
  }
  auto impl = std::make_unique<Impl>();
  const int samples = r * params.frame_ms / 1000;
  impl->setup(params, samples);
  impl_ = std::move(impl);
  params_ = params;
  frame_samples_ = samples;
}

void VoiceActivityDetector::reset() {
  if (!impl_) return;
  impl_->setup(params_, frame_samples_);
}

bool VoiceActivityDetector::process(std::span<const float> frame) {
  if (!impl_) throw std::invalid_argument("voice activity: process() before configure()");
  if (frame.size() != static_cast<size_t>(frame_samples_)) {
    throw std::invalid_argument("voice activity: a frame of " + std::to_string(frame.size()) + " samples, expected " +
                                std::to_string(frame_samples_) + " (" + std::to_string(params_.frame_ms) + " ms at " +
                                std::to_string(params_.sample_rate) + " Hz)");
  }
  webrtc::AudioFrame& f = impl_->frame;
  for (size_t i = 0; i < frame.size(); ++i) f.data_[i] = to_pcm16(frame[i]);
  f.samples_per_channel_ = frame.size();
  f.sample_rate_hz_ = params_.sample_rate;
  f.num_channels_ = 1;
  const int rc = impl_->apm->ProcessStream(&f);
  if (rc != webrtc::AudioProcessing::kNoError) {
    throw std::runtime_error("WebRTC ProcessStream failed with code " + std::to_string(rc));
  }
  return impl_->apm->voice_detection()->stream_has_voice();
}

}  // namespace masa::vad
