// beamformmvdr: MVDR beamformer (smoothed covariance, diagonal loading, 50-6000 Hz) steered at /theta; /jackaudio.
#include "beamform_agent.hpp"

namespace masa::agents {

class BeamformMvdr : public BeamformAgent {
 public:
  BeamformMvdr() : BeamformAgent(beamforming::Method::Mvdr, false) {}
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::BeamformMvdr, "beamformmvdr")
