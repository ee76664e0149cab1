// lstmmask: streaming STFT-mask enhancement of the beamformer's 16 kHz output (/jackaudio → /jackaudio_filtered).
#include "lstmmask_agent.hpp"

namespace masa::agents {

class LstmMaskAgent : public LstmMaskAgentBase {
 public:
  LstmMaskAgent() : LstmMaskAgentBase(false) {}
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::LstmMaskAgent, "lstmmask")
