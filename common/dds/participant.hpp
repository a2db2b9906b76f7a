#pragma once
// RAII facade over a Fast DDS DomainParticipant and its endpoints, in mmt vocabulary: one participant per
// process, QoS only from XML profiles (named in common/dds/names.hpp), typed writers and readers for the IDL
// types. Construction errors are ConfigError (bad file, unknown profile: exit 2) or RuntimeError.
// ParticipantOptions may replace the profile's transports (the network emulator, the latency benchmark); every
// such participant also closes the paths that would bypass its transport: data-sharing and intraprocess delivery.
#include <cstddef>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/netem/netem_spec.hpp"
#include "common/netem/netem_transport.hpp"
#include "mmt_types.h"
#include "mmt_typesPubSubTypes.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class DataWriter;
class DataReader;
class StatusCondition;
class WaitSet;
}  // namespace eprosima::fastdds::dds

namespace mmt::dds {

//! Which XML file to load: `cli_value` if given, else $FASTRTPS_DEFAULT_PROFILES_FILE, else `fallback`.
//! Clears that variable (and disables DEFAULT_FASTRTPS_PROFILES.xml) so Fast DDS never loads a file twice.
std::string resolve_qos_file(const std::string& cli_value, const std::string& fallback);

//! The endpoint profiles (data_writer, data_reader) that go with the participant profiles file `qos_file`: none
//! ("") when the file defines endpoint profiles itself (a self-contained file of one's own), else endpoints.xml
//! beside it when there is one, else the source tree's qos/endpoints.xml.
std::string endpoints_file_for(const std::string& qos_file);

//! Loads a profiles file and the endpoint profiles that go with it (endpoints_file_for), each once per process;
//! ConfigError naming the file when it is missing or malformed.
void load_qos_profiles(const std::string& path);

template <typename T> struct TypeTraits;
#define MMT_DDS_TYPE(T) \
  template <> struct TypeTraits<mmt::msg::T> { using PubSub = mmt::msg::T##PubSubType; }
MMT_DDS_TYPE(SceneInfo);
MMT_DDS_TYPE(ObjectDescriptor);
MMT_DDS_TYPE(ObjectPose);
MMT_DDS_TYPE(OperatorState);
MMT_DDS_TYPE(SlaveState);
MMT_DDS_TYPE(NodeStatus);
#undef MMT_DDS_TYPE

//! The generated type support with a decoder that never throws: fastddsgen's deserialize() catches only
//! NotEnoughMemoryException, so a peer's malformed payload (an unknown encapsulation, a string or sequence over
//! its bound) would throw inside the middleware's receive thread. Every reader and writer of ours registers this;
//! the DDS fuzz targets decode through it too.
template <typename T>
class SafeTypeSupport final : public TypeTraits<T>::PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return TypeTraits<T>::PubSub::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
};

class Participant;

//! Which transports a participant uses; anything but kProfile is loopback-only whatever the profile says.
enum class Transport {
  kProfile,      //!< the participant profile's transports
  kUdpLoopback,  //!< UDPv4 on 127.0.0.1 only
  kShm,          //!< shared memory only
};

struct ParticipantOptions {
  Transport transport = Transport::kProfile;
  //! Receive through the in-process network emulator (--netem): UDPv4 on 127.0.0.1 through it and nothing else
  //! (overrides `transport`), so every datagram this participant receives is delayed, dropped or duplicated.
  std::optional<netem::NetemSpec> netem;
  //! With `netem`: called with every datagram the emulator receives (tests look for plaintext on the wire).
  std::function<void(const unsigned char* bytes, std::size_t size)> wire_tap{};
  //! Extra participant properties (name, value), appended to the profile's: e.g. DDS Security's dds.sec.*.
  std::vector<std::pair<std::string, std::string>> properties{};
  //! With `netem`: drops every received datagram for which it returns true (tests that lose one message).
  std::function<bool(const unsigned char* bytes, std::size_t size)> drop_if{};
  //! Two machines: UDPv4 on this address only (and the emulator's, with `netem`), the profile's peers kept.
  std::string interface_address{};
  //! "ADDR:PORT" of a Fast DDS Discovery Server (id 0): this participant becomes its client.
  std::string discovery_server{};
};

//! QoS health of an endpoint since it was created.
struct EndpointHealth {
  std::uint64_t deadline_missed = 0;  //!< deadline periods missed: offered (writer) or requested (reader)
  std::uint64_t liveliness_lost = 0;  //!< reader: times a matched writer lost liveliness; writer: its own losses
  int writers_alive = 0;              //!< reader: matched writers currently alive
};

//! An endpoint's identity on the wire (its RTPS GUID: participant prefix and entity id): what a reader learns of
//! each sample's writer, which no payload can forge. All zero: none.
using EndpointId = std::array<std::uint8_t, 16>;
//! Hex, as Fast DDS prints GUIDs: "prefix|entity" (12 and 4 bytes); "none" when all zero.
std::string to_string(const EndpointId& id);

//! Untyped core of Writer<T>/Reader<T>; owns its endpoint and deletes it with the participant alive.
class Endpoint {
 public:
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;
  //! Number of currently matched remote endpoints.
  int matched() const;
  //! Deadline and liveliness counters (the deadline and liveliness QoS come from the profile).
  EndpointHealth health() const;
  //! This endpoint's GUID.
  EndpointId id() const;
  //! Readers: how many times a matched writer lost liveliness (cheap: an atomic), and the latest such writer
  //! (all zero before any; any thread).
  std::uint64_t liveliness_losses() const;
  EndpointId last_lost_writer() const;
  //! Readers: calls `notify` on Fast DDS's receive thread when data arrives (a listener), instead of leaving it
  //! to the StatusCondition. For the latency benchmark's comparison; the nodes wait on a ReadySet.
  void on_data_available(std::function<void()> notify);

 protected:
  Endpoint(Participant& p, eprosima::fastdds::dds::DataWriter* w, eprosima::fastdds::dds::DataReader* r);
  ~Endpoint();
  Participant* participant_;
  eprosima::fastdds::dds::DataWriter* writer_;
  eprosima::fastdds::dds::DataReader* reader_;
  struct LivenessListener;  // counts every alive -> not-alive change, which polling could miss
  std::unique_ptr<LivenessListener> listener_;
};

template <typename T>
class Writer final : public Endpoint {
 public:
  //! Best-effort writers never block; a reliable writer may block up to its max_blocking_time. Returns false
  //! when the middleware refused the sample.
  bool write(const T& sample);
 private:
  friend class Participant;
  using Endpoint::Endpoint;
};

template <typename T>
class Reader final : public Endpoint {
 public:
  //! Takes the next unread valid sample; false when there is none. `writer`, when given, receives the GUID of the
  //! sample's writer.
  bool take(T& out, EndpointId* writer = nullptr);
  eprosima::fastdds::dds::StatusCondition& data_available_condition();
 private:
  friend class Participant;
  using Endpoint::Endpoint;
};

class Participant {
 public:
  //! Creates the participant from profile kParticipant in the loaded profiles; domain >= 0 overrides the profile's.
  Participant(const std::string& qos_file, int domain, const ParticipantOptions& options = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  //! `ownership_strength` >= 0 replaces the profile's (it matters on topics whose profile says EXCLUSIVE
  //! ownership: readers follow the strongest live writer).
  template <typename T>
  std::unique_ptr<Writer<T>> make_writer(const std::string& topic, const std::string& profile,
                                         int ownership_strength = -1) {
    return std::unique_ptr<Writer<T>>(
        new Writer<T>(*this, create_writer(topic, register_type<T>(), profile, ownership_strength), nullptr));
  }
  template <typename T>
  std::unique_ptr<Reader<T>> make_reader(const std::string& topic, const std::string& profile) {
    return std::unique_ptr<Reader<T>>(
        new Reader<T>(*this, nullptr, create_reader(topic, register_type<T>(), profile)));
  }

  int domain_id() const;
  //! Times this participant re-announced its endpoints to repair lost endpoint discovery (see the .cpp).
  std::uint64_t reannouncements() const;
  const std::string& qos_file() const { return qos_file_; }
  //! The endpoint profiles file loaded beside it (empty: the QoS file has its own).
  const std::string& endpoints_file() const { return endpoints_file_; }
  //! The emulator's counters, or nullptr without --netem.
  const netem::NetemStats* netem_stats() const { return netem_stats_.get(); }

 private:
  friend class Endpoint;
  template <typename T> std::string register_type() { return register_type_support(new SafeTypeSupport<T>()); }
  std::string register_type_support(eprosima::fastdds::dds::TopicDataType* type);
  eprosima::fastdds::dds::Topic* topic_for(const std::string& name, const std::string& type);
  eprosima::fastdds::dds::DataWriter* create_writer(const std::string& topic, const std::string& type,
                                                    const std::string& profile, int ownership_strength);
  eprosima::fastdds::dds::DataReader* create_reader(const std::string& topic, const std::string& type,
                                                    const std::string& profile);
  void destroy(eprosima::fastdds::dds::DataWriter* w, eprosima::fastdds::dds::DataReader* r);
  std::string where() const;  // "QoS file(s) … has/have", for a missing endpoint profile

  struct Reannouncer;

  std::string qos_file_;
  std::string endpoints_file_;
  bool bypasses_closed_ = false;  // data-sharing forced off on every endpoint
  std::shared_ptr<netem::NetemStats> netem_stats_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::vector<eprosima::fastdds::dds::Topic*> topics_;
  std::mutex entities_mutex_;  // endpoint creation and deletion vs the re-announcements
  std::unique_ptr<Reannouncer> reannouncer_;  // stopped first in the destructor, freed after the participant
};

//! Waits on several readers' data-available conditions at once (a Fast DDS WaitSet), so one thread we own
//! handles all incoming data instead of middleware listener threads.
class ReadySet {
 public:
  ReadySet();
  ~ReadySet();
  ReadySet(const ReadySet&) = delete;
  ReadySet& operator=(const ReadySet&) = delete;
  template <typename T> void attach(Reader<T>& r) { attach_condition(r.data_available_condition()); }
  //! Blocks until some attached reader has data or the timeout passes; true when data is available.
  bool wait(double timeout_s);

 private:
  void attach_condition(eprosima::fastdds::dds::StatusCondition& c);
  std::unique_ptr<eprosima::fastdds::dds::WaitSet> waitset_;
};

}  // namespace mmt::dds
