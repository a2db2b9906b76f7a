// mmt/poses and mmt/ground_truth as a hostile peer could send them: decoded, validated, gated and stored for a
// known object, as the master's network thread does; a valid one is then applied to a local model.
#include <cstddef>
#include <cstdint>

#include "common/dds/convert.hpp"
#include "domains/master/node/network_input.hpp"
#include "tests/fuzz/dds_decode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  mmt::msg::ObjectPose p;
  if (!mmt::fuzz::decode(data + 1, size - 1, p)) return 0;
  mmt::master::ModelMailbox mailbox;
  mmt::master::TruthBoard truth;
  mmt::master::NetworkCounters counters;
  mmt::master::NetworkInput input(mailbox, &truth, counters);
  mmt::msg::ObjectDescriptor box;
  box.object_id(p.object_id() == 0 ? 1 : p.object_id());
  box.shape(mmt::msg::SHAPE_BOX);
  box.box_size(mmt::dds::to_wire(Eigen::Vector3d(0.2, 0.1, 0.06)));
  box.mass(0.3);
  box.friction(0.5);
  box.initial_pose(mmt::dds::to_wire(mmt::Pose{}));
  input.on_object(box);
  input.on_pose(p, (data[0] & 1) != 0);
  if (auto t = mailbox.target(0).load()) {
    mmt::master::PhysicsWorld world;
    auto nb = mailbox.take_new_body();
    if (nb && world.refusal(nb->body.get()) == nullptr) {
      const int b = world.add(std::move(nb->body));
      world.set_target(b, t->pose(), t->velocity(), t->spin(), 0.05);
      world.step();
    }
  }
  return 0;
}
