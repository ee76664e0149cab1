// lstmmaskmix: streaming STFT-mask enhancement from the target and interference beams
// (/jackaudiostereo → /jackaudio_filtered).
#include "lstmmask_agent.hpp"

namespace masa::agents {

class LstmMaskMixAgent : public LstmMaskAgentBase {
 public:
  LstmMaskMixAgent() : LstmMaskAgentBase(true) {}
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::LstmMaskMixAgent, "lstmmaskmix")
