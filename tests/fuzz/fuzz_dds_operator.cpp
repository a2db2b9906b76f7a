// mmt/operator as a hostile peer could send it: decoded and offered to the slave's command gate; an accepted
// command drives the impedance controller.
#include <cstddef>
#include <cstdint>

#include "domains/controlled/slave/command_gate.hpp"
#include "domains/controlled/slave/impedance.hpp"
#include "tests/fuzz/dds_decode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mmt::msg::OperatorState o;
  if (!mmt::fuzz::decode(data, size, o)) return 0;
  mmt::controlled::CommandGate gate(mmt::controlled::Workspace{}, 0.1);
  const mmt::Nanos now = 1'800'000'000'000'000'000;
  gate.offer(o, now);
  if (auto cmd = gate.current(now)) {
    mmt::controlled::ImpedanceController c(mmt::controlled::ImpedanceConfig{});
    c.reset(Eigen::Vector3d::Zero());
    const Eigen::Vector3d f = c.update(cmd->position, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.001);
    if (!f.allFinite()) __builtin_trap();  // an accepted command must never produce a non-finite force
  }
  return 0;
}
