#pragma once
// FaceObserver: where the slave met a face, against where the local model had it (telemetry thread). Each slave
// state that executed one of this station's commands while touching the object the proxy touched then gives
// the face's offset along its normal: n · (the slave's tool − the proxy of that command), with n the direction
// of the slave's contact force (the remote tool is frictionless: its force is the face's outward normal). Proxy
// and tool are spheres of the same radius on the two faces, so the offset is 0 where the model is right, and
// times the stiffness it is the force error along the push. The model is compared as it was when it produced the
// command: the slave meets the face a command delay after the model rendered it, as it was predicted to.
// No allocation per sample.
#include <array>
#include <cstdint>
#include <optional>

#include "domains/master/model/haptic_loop.hpp"
#include "domains/master/model/model_mailbox.hpp"
#include "domains/master/node/network_input.hpp"

namespace mmt::master {

class FaceObserver {
 public:
  static constexpr double kMinForceN = 0.3;    //!< a lighter touch gives no reliable normal
  static constexpr double kMaxOffsetM = 0.005;  //!< beyond this the two touch different faces or edges

  //! A haptic sample that went out as a command.
  void sent(const TelemetrySample& t);
  //! A slave state that executed this station's command: the face it met, for the object it touched.
  struct Face {
    std::uint32_t object_id = 0;
    FaceSample sample;
  };
  std::optional<Face> on_slave_state(const SlaveSample& s);

 private:
  struct Sent {
    std::uint64_t tick = 0;
    Nanos stamp_ns = 0;
    std::array<double, 3> proxy{};
    std::int32_t contact_id = -1;
  };
  std::array<Sent, 4096> sent_{};  // by tick: 4 s of commands at 1 kHz, more than any round trip
};

}  // namespace mmt::master
