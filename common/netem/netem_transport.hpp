#pragma once
// The in-process network emulator as a Fast DDS transport: a ChainingTransport over UDPv4 bound to 127.0.0.1,
// which passes sends straight through and queues every received datagram by its NetemModel fate; one worker
// thread delivers each to Fast DDS when it is due (in order unless the spec asks for reordering). Installed on one
// participant it delays what that participant receives, so each direction is set on its receiving side.
// Closing an input channel purges its queued datagrams first, and delivery runs under the same lock, so a
// closed (freed) receiver is never called. Only the factory is exposed: Fast DDS's transport headers stay in the
// .cpp, and the model itself (netem_model.hpp) is what the unit tests exercise.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/netem/netem_spec.hpp"

namespace eprosima::fastdds::rtps {
struct TransportDescriptorInterface;
}  // namespace eprosima::fastdds::rtps

namespace mmt::netem {

//! Participant ids probed on 127.0.0.1 by unicast discovery (Fast DDS's default is 4). Ids grow within a process,
//! and a test process makes many participants.
inline constexpr std::uint32_t kLoopbackPeersRange = 16;

//! Live counters of one emulator; the transport's threads write them, anyone may read them.
struct NetemStats {
  std::atomic<std::uint64_t> received{0};    //!< datagrams that reached the emulator
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> duplicated{0};
  std::atomic<std::uint64_t> reordered{0};
  std::atomic<std::uint64_t> delivered{0};   //!< handed to Fast DDS (duplicates count twice)
  std::atomic<std::uint64_t> purged{0};      //!< queued when their channel closed
  std::atomic<std::uint64_t> outage_dropped{0};  //!< of `dropped`: arrived during the spec's outage
  //! Optional wire tap: sees every received datagram's bytes as they arrived (before any fate), on the receive
  //! thread. Set before the participant is created and never changed after (the tests' plaintext check).
  std::function<void(const unsigned char* bytes, std::size_t size)> tap;
  //! Optional: a datagram for which this returns true is dropped whatever the spec says (tests that lose one
  //! particular RTPS message). Same rules as `tap`.
  std::function<bool(const unsigned char* bytes, std::size_t size)> drop_if;
};

//! The summary-JSON object of an emulator: {spec, received, dropped, duplicated, reordered, delivered, purged,
//! outage_dropped}.
nlohmann::json netem_json(const NetemSpec& spec, const NetemStats& stats);

//! A transport descriptor for DomainParticipantQos::transport().user_transports.
//! `interface_address`: the UDP address it binds; empty = 127.0.0.1 (this host only); "*" = every interface.
std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> make_netem_transport(
    const NetemSpec& spec, std::shared_ptr<NetemStats> stats, const std::string& interface_address = "");

}  // namespace mmt::netem
