// demucsmix: DemucsMix enhancement from the target and interference estimates of beamformphasemix
// (/jackaudiostereo → /jackaudio_filtered).
#include "demucs_agent.hpp"

namespace masa::agents {

class DemucsMixAgent : public DemucsAgentBase {
 public:
  DemucsMixAgent() : DemucsAgentBase(true) { set_default_model("models/demucsmix-small.safetensors"); }
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::DemucsMixAgent, "demucsmix")
