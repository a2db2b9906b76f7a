// mmt/objects as a hostile peer could send them: decoded, validated and (when valid) built into a body and
// inserted into a local model, as the master's network thread and haptic tick do.
#include <cstddef>
#include <cstdint>

#include "domains/master/node/network_input.hpp"
#include "domains/master/model/physics_world.hpp"
#include "tests/fuzz/dds_decode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mmt::msg::ObjectDescriptor d;
  if (!mmt::fuzz::decode(data, size, d)) return 0;
  mmt::master::ModelMailbox mailbox;
  mmt::master::NetworkCounters counters;
  mmt::master::NetworkInput input(mailbox, nullptr, counters);
  input.on_object(d);
  static mmt::master::PhysicsWorld world;  // one world: each accepted body must be refused or added, never throw
  while (auto nb = mailbox.take_new_body()) {
    if (world.refusal(nb->body.get()) == nullptr) world.add(std::move(nb->body));
  }
  if (world.body_count() > 0) world.step();
  return 0;
}
