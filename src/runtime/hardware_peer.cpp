#include "grindforce/runtime/hardware_peer.hpp"

namespace grindforce::runtime {

void HardwarePeer::connect_to_controller() {
  if (controller_.sin_addr.s_addr != htonl(INADDR_ANY)) socket_.connect(controller_);
}

}  // namespace grindforce::runtime
