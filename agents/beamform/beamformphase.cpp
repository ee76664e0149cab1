// beamformphase: phase-based frequency masking steered at /theta; target on out and /jackaudio.
#include "beamform_agent.hpp"

namespace masa::agents {

class BeamformPhase : public BeamformAgent {
 public:
  BeamformPhase() : BeamformAgent(beamforming::Method::PhaseMask, false) {}
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::BeamformPhase, "beamformphase")
