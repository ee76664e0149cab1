// beamformmvdrmix: MVDR plus interference = reference − target; /jackaudiostereo.
#include "beamform_agent.hpp"

namespace masa::agents {

class BeamformMvdrMix : public BeamformAgent {
 public:
  BeamformMvdrMix() : BeamformAgent(beamforming::Method::Mvdr, true) {}
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::BeamformMvdrMix, "beamformmvdrmix")
