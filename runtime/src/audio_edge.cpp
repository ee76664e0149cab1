#include <algorithm>

#include "masa/runtime/graph.hpp"

namespace masa::rt {

void fill_edge(AudioEdge& e, const float* const* src, int frames) {
  AudioInput& dst = *e.dest_port;
  const int nch = static_cast<int>(e.channels.size());
  if (!e.resampler) {
    const int n = std::min(frames, dst.max_frames());
    for (int k = 0; k < nch; ++k) std::copy_n(src[k], n, dst.writable(k).data());
    dst.set_frames(n);
    return;
  }
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < nch; ++k) e.interleaved_in[static_cast<size_t>(f * nch + k)] = src[k][f];
  const size_t room = std::min(e.interleaved_out.size(), static_cast<size_t>(dst.max_frames() * nch));
  const size_t produced =
      e.resampler->process({e.interleaved_in.data(), static_cast<size_t>(frames * nch)}, {e.interleaved_out.data(), room});
  const int n = std::min(static_cast<int>(produced), dst.max_frames());
  for (int k = 0; k < nch; ++k) {
    float* d = dst.writable(k).data();
    for (int f = 0; f < n; ++f) d[f] = e.interleaved_out[static_cast<size_t>(f * nch + k)];
  }
  dst.set_frames(n);
}

}  // namespace masa::rt
