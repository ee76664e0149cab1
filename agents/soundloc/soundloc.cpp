// soundloc: multi-speaker DOA tracking (docs/design.md §9, docs/decisions.md D2/D3). A thin adapter: the
// algorithm is masa::localization::SoundLocalizer; this file binds it to ports, topics and
// parameters.
#include <algorithm>
#include <cmath>

#include "masa/core/angles.hpp"
#include "masa/localization/sound_localizer.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class SoundLoc : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc(
        "Multi-speaker direction of arrival: GCC-PHAT per mic pair in a band (default 0.5-8 kHz), coherence test "
        "across the pairs, a history of coherent DOAs clustered by circular k-means, one Kalman filter per cluster. "
        "Publishes the filtered directions on /theta_est (confidence = cluster size) and tracks with persistent ids "
        "on /masa/tracks; frequencies on /doafrequencies are masked before the cross-spectrum.");
    in_ = &d.audio_input("mics", {rt::kSampleRate, 0, "one channel per mic of the set's array (channel c = mic c), 3 or more"});
    theta_pub_ = &d.publisher<msg::DOA>("/theta_est", "directions (deg) and confidences (cluster sizes) of the current sources");
    tracks_pub_ = &d.publisher<msg::Tracks>("/masa/tracks", "current tracks: persistent id, azimuth (deg), confidence, age (s)");
    d.subscribe<msg::Frequencies>("/doafrequencies", "frequencies (Hz) to ignore; an empty list clears the mask",
                                  [this](const msg::Frequencies& m, const rt::MessageInfo&) { on_frequencies(m); });

    auto& tp = p_.tracker;
    d.param("max_sources", &tp.max_sources, "most simultaneous sources (k-means clusters / published tracks)").range(1, 16);
    d.param("freq_min", &p_.gcc.freq_min, "lower edge of the GCC-PHAT band").unit("Hz").range(0.0, 24000.0);
    d.param("freq_max", &p_.gcc.freq_max, "upper edge of the GCC-PHAT band").unit("Hz").range(0.0, 24000.0);
    d.param("phat_beta", &p_.gcc.phat_beta,
            "PHAT-β weighting of the cross-spectrum, G/|G|^β: 1 = PHAT (every bin alike), lower = strong bins count more")
        .range(0.0, 1.0);
    d.param("gcc_threshold", &p_.gcc_threshold,
            "least mean GCC-PHAT peak over the pairs, normalised by the bins used (1 = all bins agree; the reference's "
            "100/256 is 0.39)")
        .range(0.0, 1.0);
    d.param("coherence_threshold", &p_.coherence_deg,
            "how far the pairs may disagree with the fused DOA: each pair's delay error, as the turn causing it at broadside")
        .unit("deg")
        .range(0.5, 90.0);
    d.param("near_field", &p_.fit.near_field,
            "refine the azimuth for the curvature of a source assumed_range away (spherical wave); off: far-field fit");
    d.param("assumed_range", &p_.fit.range_m, "near field: the source range the refinement assumes (3 mics cannot measure it)")
        .unit("m")
        .range(0.3, 100.0);
    d.param("max_elevation", &p_.fit.max_elevation_deg,
            "largest talker elevation above or below the array plane that the fit allows (more shows as disagreement)")
        .unit("deg")
        .range(0.0, 80.0);
    d.param("mask_range", &p_.mask_range_bins, "half-width of the notch around each /doafrequencies entry (1 bin = 23.4 Hz)")
        .unit("bins")
        .range(0, 64);
    d.param("gate_margin", &p_.gate.margin_db, "energy gate: how far a block's band power must exceed the noise floor")
        .unit("dB")
        .range(0.0, 60.0);
    d.param("gate_floor_rise", &p_.gate.floor_rise_db_per_s, "energy gate: fastest rise of the noise floor (it falls at once)")
        .unit("dB/s")
        .range(0.0, 100.0);
    d.param("gate_min_level", &p_.gate.min_level_db, "energy gate: least band power analysed, re full-scale mean square")
        .unit("dB")
        .range(-300.0, 0.0);
    d.param("history_length", &tp.history_length, "most coherent DOAs kept for the clustering").range(3, 1024);
    d.param("history_max_age", &tp.history_max_age_s, "coherent DOAs older than this leave the history").unit("s").range(0.05, 60.0);
    d.param("min_cluster_size", &tp.min_cluster_size, "least history entries for a cluster (and its track) to exist").range(1, 1024);
    d.param("cluster_radius", &tp.cluster_radius_deg, "a DOA farther than this from every centroid is an outlier")
        .unit("deg")
        .range(1.0, 180.0);
    d.param("max_silence", &tp.max_silence_s, "a cluster whose newest DOA is older than this dissolves (its track is held)")
        .unit("s")
        .range(0.05, 60.0);
    d.param("merge_distance", &tp.merge_distance_deg, "clusters closer than this merge").unit("deg").range(0.0, 90.0);
    d.param("hold_time", &tp.hold_time_s, "how long a track without a cluster keeps its id for a source that resumes nearby")
        .unit("s")
        .range(0.0, 600.0);
    d.param("kalman_acceleration_var", &tp.kalman.acceleration_var, "Kalman process noise (white acceleration on the unit circle)")
        .unit("1/s^4")
        .range(0.0, 1e6);
    d.param("kalman_measurement_var", &tp.kalman.measurement_var, "Kalman measurement variance on the unit circle (0.005 ~ 4 deg)")
        .range(1e-8, 10.0);
    d.param("kalman_huber", &tp.kalman.huber_deg,
            "robust Kalman update: DOAs farther than this from the track count less (Huber weight); 0 = plain update")
        .unit("deg")
        .range(0.0, 90.0);
    d.param("azimuth_offset", &azimuth_offset_deg_,
            "added to every published azimuth (/theta_est, /masa/tracks): the array's mounting rotation, or the "
            "θ_est error of the DOA-correction protocol")
        .unit("deg")
        .range(-180.0, 180.0);
    d.param("publish_period", &publish_period_s_, "period of /theta_est (at most 5 Hz)").unit("s").range(0.2, 60.0);
    d.param("tracks_period", &tracks_period_s_, "period of /masa/tracks").unit("s").range(0.02, 60.0);

    theta_timer_ = &d.timer("publish_theta", "publishes the current directions on /theta_est when there are any",
                            publish_period_s_, [this](rt::TimePoint now) { publish_theta(now); });
    tracks_timer_ = &d.timer("publish_tracks", "publishes the current tracks on /masa/tracks", tracks_period_s_,
                             [this](rt::TimePoint now) { publish_tracks(now); });
    nonfinite_ = &d.counter("skipped_nonfinite_blocks", "blocks skipped because a sample was NaN or infinite");
    analysed_ = &d.counter("analysed_blocks", "blocks that passed the energy gate");
    coherent_ = &d.counter("coherent_doas", "blocks whose pairs agreed on a direction (entered the history)");
    bad_freq_ = &d.warning("bad_frequencies",
                           "/doafrequencies entries that are NaN, negative or above the Nyquist frequency were ignored");
  }

  void configure(const rt::ConfigureContext& ctx) override {
    if (ctx.array == nullptr) throw rt::ConfigError("soundloc needs the set's microphone array (set 'array:' in the set file)");
    if (!in_->connected() || in_->channels() == 0) throw rt::ConfigError("input 'mics' is not connected");
    if (in_->channels() != ctx.array->mic_count()) {
      throw rt::ConfigError("input 'mics' has " + std::to_string(in_->channels()) + " channels but array '" + ctx.array->name +
                            "' has " + std::to_string(ctx.array->mic_count()) + " mics");
    }
    if (!(p_.gcc.freq_max > p_.gcc.freq_min)) {
      throw rt::ConfigError("parameter freq_max (" + std::to_string(p_.gcc.freq_max) + " Hz) must be above freq_min (" +
                            std::to_string(p_.gcc.freq_min) + " Hz)");
    }
    if (p_.tracker.min_cluster_size > p_.tracker.history_length) {
      throw rt::ConfigError("parameter min_cluster_size (" + std::to_string(p_.tracker.min_cluster_size) +
                            ") must not exceed history_length (" + std::to_string(p_.tracker.history_length) + ")");
    }
    p_.gcc.sample_rate = rt::kSampleRate;
    p_.gcc.block_frames = rt::kBlockFrames;
    try {
      loc_.configure(p_, *ctx.array);
    } catch (const std::invalid_argument& e) {
      throw rt::ConfigError(e.what());
    }
    channel_ptrs_.assign(static_cast<size_t>(in_->channels()), nullptr);
    theta_timer_->set_period(publish_period_s_);
    tracks_timer_->set_period(tracks_period_s_);
  }

  void activate() override { loc_.reset(); }

  void process(const rt::Block& block) override {
    for (int c = 0; c < in_->channels(); ++c) channel_ptrs_[static_cast<size_t>(c)] = in_->channel(c).data();
    const auto r = loc_.process(channel_ptrs_, in_->frames(), block.end().seconds());
    if (!r.finite) nonfinite_->add();
    if (r.gate_open) analysed_->add();
    if (r.coherent) coherent_->add();
  }

  const localization::SoundLocalizer& localizer() const { return loc_; }

 private:
  void on_frequencies(const msg::Frequencies& m) {
    // The array length counts, not the `size` field (docs/decisions.md B10).
    if (loc_.set_mask(m.w.span()) > 0) bad_freq_->raise();
  }

  void publish_theta(rt::TimePoint now) {
    msg::DOA m;
    m.header = now.header();
    for (const auto& s : loc_.tracker().slots()) {
      if (s.state != localization::TrackSlot::State::Active) continue;
      if (!m.doas.push_back(static_cast<float>(published_azimuth(s)))) break;
      m.confs.push_back(static_cast<float>(s.size));
    }
    m.size = static_cast<uint16_t>(m.doas.size());
    if (m.size > 0) theta_pub_->publish(m);
  }

  void publish_tracks(rt::TimePoint now) {
    msg::Tracks m;
    m.header = now.header();
    for (const auto& s : loc_.tracker().slots()) {
      if (s.state != localization::TrackSlot::State::Active) continue;
      msg::Track t;
      t.id = s.id;
      t.azimuth = static_cast<float>(published_azimuth(s));
      t.confidence = static_cast<float>(s.size);
      t.age = static_cast<float>(std::max(0.0, now.seconds() - s.born_s));
      if (!m.tracks.push_back(t)) break;
    }
    tracks_pub_->publish(m);
  }

  double published_azimuth(const localization::TrackSlot& s) const { return wrap180(s.azimuth_deg() + azimuth_offset_deg_); }

  localization::SoundLocParams p_;
  localization::SoundLocalizer loc_;
  double azimuth_offset_deg_ = 0.0;
  double publish_period_s_ = 0.2;
  double tracks_period_s_ = 0.1;
  std::vector<const float*> channel_ptrs_;
  rt::AudioInput* in_ = nullptr;
  rt::Publisher<msg::DOA>* theta_pub_ = nullptr;
  rt::Publisher<msg::Tracks>* tracks_pub_ = nullptr;
  rt::Timer* theta_timer_ = nullptr;
  rt::Timer* tracks_timer_ = nullptr;
  rt::Counter* nonfinite_ = nullptr;
  rt::Counter* analysed_ = nullptr;
  rt::Counter* coherent_ = nullptr;
  rt::Warning* bad_freq_ = nullptr;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::SoundLoc, "soundloc")
