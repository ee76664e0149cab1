// demucs: causal Demucs enhancement of the beamformer's 16 kHz output (/jackaudio → /jackaudio_filtered).
#include "demucs_agent.hpp"

namespace masa::agents {

class DemucsAgent : public DemucsAgentBase {
 public:
  DemucsAgent() : DemucsAgentBase(false) {}
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::DemucsAgent, "demucs")
