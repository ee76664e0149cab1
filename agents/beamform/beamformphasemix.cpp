// beamformphasemix: phase masking plus the cumulative-interference estimate; [target, interference] on /jackaudiostereo.
#include "beamform_agent.hpp"

namespace masa::agents {

class BeamformPhaseMix : public BeamformAgent {
 public:
  BeamformPhaseMix() : BeamformAgent(beamforming::Method::PhaseMask, true) {}
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::BeamformPhaseMix, "beamformphasemix")
