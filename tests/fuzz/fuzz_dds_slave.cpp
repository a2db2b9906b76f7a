// mmt/slave and mmt/scene as a hostile peer could send them: decoded, validated and paired with remembered
// commands (the master's transparency meter).
#include <cstddef>
#include <cstdint>

#include "domains/master/node/network_input.hpp"
#include "domains/master/node/transparency.hpp"
#include "tests/fuzz/dds_decode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  mmt::master::ModelMailbox mailbox;
  mmt::master::NetworkCounters counters;
  mmt::master::NetworkInput input(mailbox, nullptr, counters);
  if (data[0] & 1) {
    mmt::msg::SceneInfo scene;
    if (mmt::fuzz::decode(data + 1, size - 1, scene)) input.on_scene(scene);
    return 0;
  }
  mmt::msg::SlaveState s;
  if (!mmt::fuzz::decode(data + 1, size - 1, s)) return 0;
  input.on_slave(s);
  static mmt::master::TransparencyMeter meter;
  meter.sent(s.command_seq(), Eigen::Vector3d(1.0, 0.0, 0.0), 1);
  while (auto v = input.slave_states().pop()) meter.received(*v);
  if (!(meter.rms_n() >= 0.0)) __builtin_trap();  // a validated sample must never make the figure NaN
  return 0;
}
