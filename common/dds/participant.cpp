#include "common/dds/participant.hpp"

#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <filesystem>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <functional>
#include <mutex>
#include <queue>
#include <set>
#include <thread>

#include "common/dds/dds_log.hpp"
#include "common/dds/names.hpp"
#include "common/dds/qos_check.hpp"
#include "common/error.hpp"
#include "common/lockfree.hpp"
#include "common/thread.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace mmt::dds {
namespace {
constexpr const char* kProfilesEnv = "FASTRTPS_DEFAULT_PROFILES_FILE";
const char* kFix = "pass --qos with a valid Fast DDS profiles file (the default is the repo's qos/mmt.xml)";
// The endpoint profiles beside a participant profiles file (qos/endpoints.xml in the source tree).
constexpr const char* kEndpointsFile = "endpoints.xml";

// Replaces the profile's transports as `options` ask, loopback only. Multicast on `lo` is not guaranteed, so
// UDP participants also find each other by unicast on 127.0.0.1 (Fast DDS probes the first few participant ports).
void apply_transport(fdds::DomainParticipantQos& qos, const ParticipantOptions& options,
                     std::shared_ptr<netem::NetemStats>& netem_stats) {
  auto& t = qos.transport();
  t.use_builtin_transports = false;
  t.user_transports.clear();
  bool udp = true;
  if (options.netem) {
    netem_stats = std::make_shared<netem::NetemStats>();
    netem_stats->tap = options.wire_tap;
    netem_stats->drop_if = options.drop_if;
    // A Discovery Server is another host: the emulator then uses every interface (see the README, Two machines).
    t.user_transports.push_back(netem::make_netem_transport(
        *options.netem, netem_stats, options.discovery_server.empty() ? options.interface_address : "*"));
  } else if (!options.interface_address.empty()) {
    auto d = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    // Fast DDS 2.9.1: a Discovery Server client restricted by a whitelist never completes discovery (measured
    // between namespaces; eProsima/Fast-DDS#3285 describes the same); with a server, every interface is used.
    if (options.discovery_server.empty()) d->interfaceWhiteList = {options.interface_address};
    t.user_transports.push_back(d);
  } else if (options.transport == Transport::kUdpLoopback) {
    auto d = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    d->interfaceWhiteList = {"127.0.0.1"};
    d->maxInitialPeersRange = netem::kLoopbackPeersRange;
    t.user_transports.push_back(d);
  } else {
    t.user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    udp = false;
  }
  // Off this host (an interface of its own, a Discovery Server) the profile's peers are the ones to keep, less
  // any on 127.0.0.1 (a loopback profile's, e.g. qos/secure.xml's): with none left Fast DDS announces by multicast.
  if (!options.interface_address.empty() || !options.discovery_server.empty()) {
    auto& peers = qos.wire_protocol().builtin.initialPeersList;
    eprosima::fastrtps::rtps::LocatorList_t kept;
    for (const auto& l : peers)
      if (!eprosima::fastrtps::rtps::IPLocator::isLocal(l)) kept.push_back(l);
    peers = kept;
    return;
  }
  // The profile's initial peers are for its own transports (qos/mmt.xml's: UDP on 127.0.0.1). SHM-only
  // participants need Fast DDS's default, the multicast locator that SHM emulates.
  qos.wire_protocol().builtin.initialPeersList.clear();
  if (udp) {
    eprosima::fastrtps::rtps::Locator_t peer;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  }
}

// Client of a Discovery Server: `fastdds discovery -i 0` has the well-known GUID prefix of server id 0.
void apply_discovery_server(fdds::DomainParticipantQos& qos, const std::string& address_port) {
  namespace rtps = eprosima::fastrtps::rtps;
  const auto colon = address_port.rfind(':');
  rtps::RemoteServerAttributes server;
  server.ReadguidPrefix("44.53.00.5f.45.50.52.4f.53.49.4d.41");
  rtps::Locator_t locator;
  rtps::IPLocator::setIPv4(locator, address_port.substr(0, colon));
  locator.port = static_cast<std::uint32_t>(std::stoi(address_port.substr(colon + 1)));
  server.metatrafficUnicastLocatorList.push_back(locator);
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
  discovery.m_DiscoveryServers.clear();
  discovery.m_DiscoveryServers.push_back(server);
}

int profile_domain(const std::string& qos_file) {
  eprosima::fastrtps::ParticipantAttributes attr;
  if (eprosima::fastrtps::xmlparser::XMLProfileManager::fillParticipantAttributes(profile::kParticipant, attr) !=
      eprosima::fastrtps::xmlparser::XMLP_ret::XML_OK)
    throw ConfigError("QoS file '" + qos_file + "' has no participant profile '" + profile::kParticipant + "'; " +
                      kFix);
  return static_cast<int>(attr.domainId);
}
}  // namespace

// Fast DDS 2.9 repairs a lost endpoint-discovery (SEDP) sample only on a heartbeat fixed at 1 s inside
// EDPSimple, which no XML reaches: at 10 % loss endpoint matching came 1-3 s late in half the runs. Re-announcing
// our endpoints (Publisher/Subscriber::set_qos with unchanged QoS sends a fresh DATA(w)/DATA(r) and a heartbeat)
// makes every remote SEDP reader ask at once for whatever it missed. Done a few times after each newly discovered
// participant, and after each new endpoint of ours, on a thread of ours, so the middleware's discovery thread
// never waits on it.
struct Participant::Reannouncer final : fdds::DomainParticipantListener {
  using Clock = std::chrono::steady_clock;
  static constexpr std::array<std::chrono::milliseconds, 4> kAfterDiscovery{
      std::chrono::milliseconds(200), std::chrono::milliseconds(500), std::chrono::milliseconds(1000),
      std::chrono::milliseconds(2000)};

  explicit Reannouncer(std::function<void()> reannounce) : reannounce_(std::move(reannounce)) {
    thread_ = std::thread([this] { run(); });
  }
  ~Reannouncer() override { stop(); }

  //! Called once the publisher and subscriber exist; announcements due before are skipped.
  void arm() { armed_.store(true); }
  void stop() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t count() const { return count_.load(); }

  void on_participant_discovery(fdds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) schedule();
  }

  //! Re-announces at each of kAfterDiscovery from now (a new participant, or a new endpoint of ours).
  void schedule() {
    const auto now = Clock::now();
    {
      std::lock_guard lock(mutex_);
      for (const auto after : kAfterDiscovery) due_.push(now + after);
    }
    cv_.notify_all();
  }

 private:
  void run() {
    set_thread_name("mmt-dds-announce");
    std::unique_lock lock(mutex_);
    while (!stop_) {
      if (due_.empty()) {
        cv_.wait(lock);
        continue;
      }
      const auto now = Clock::now();
      if (now < due_.top()) {
        cv_.wait_until(lock, due_.top());
        continue;  // woken early (stop, or an earlier deadline) or on time: look again
      }
      while (!due_.empty() && due_.top() <= now) due_.pop();  // one announcement covers all that are due
      if (!armed_.load()) continue;
      lock.unlock();
      reannounce_();
      count_.fetch_add(1);
      lock.lock();
    }
  }

  std::function<void()> reannounce_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::priority_queue<Clock::time_point, std::vector<Clock::time_point>, std::greater<>> due_;
  bool stop_ = false;
  std::atomic<bool> armed_{false};
  std::atomic<std::uint64_t> count_{0};
  std::thread thread_;
};

struct Endpoint::LivenessListener final : fdds::DataReaderListener {
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    if (s.not_alive_count_change <= 0) return;
    EndpointId w{};
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = s.last_publication_handle.value[i];
    lost_writer.store(w);  // before the count: a reader that sees the count sees this writer
    lost.fetch_add(static_cast<std::uint64_t>(s.not_alive_count_change));
  }
  void on_data_available(fdds::DataReader*) override {
    if (data) data();
  }
  std::atomic<std::uint64_t> lost{0};
  SeqLock<EndpointId> lost_writer;
  std::function<void()> data;  // set before the data_available mask is (on_data_available below)
};

void Endpoint::on_data_available(std::function<void()> notify) {
  if (reader_ == nullptr) return;
  listener_->data = std::move(notify);
  reader_->set_listener(listener_.get(), fdds::StatusMask::liveliness_changed() << fdds::StatusMask::data_available());
}

std::string resolve_qos_file(const std::string& cli_value, const std::string& fallback) {
  std::string chosen = cli_value;
  if (chosen.empty()) {
    const char* env = std::getenv(kProfilesEnv);
    chosen = (env != nullptr && *env != '\0') ? env : fallback;
  }
  // We load the file explicitly to get an error code; Fast DDS must not also load it (or another) by itself.
  unsetenv(kProfilesEnv);
  setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
  return chosen;
}

namespace {
// One profiles file, once per process (Fast DDS refuses a profile name it already has).
void load_profiles_file(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  const std::string key = std::filesystem::weakly_canonical(path).string();
  if (loaded.count(key) != 0) return;
  if (!std::filesystem::is_regular_file(path))
    throw ConfigError("QoS file '" + path + "' does not exist or is not a file; " + kFix);
  if (!std::ifstream(path).good()) throw ConfigError("QoS file '" + path + "' cannot be read; " + kFix);
  install_dds_log();
  QuietDdsLog quiet;  // a bad file's messages go into our error, not above it
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
    const std::string said = recent_dds_messages();
    throw ConfigError("QoS file '" + path + "' is not valid Fast DDS 2.9 XML" +
                      (said.empty() ? std::string() : " (Fast DDS: " + said + ")") + "; " + kFix);
  }
  loaded.insert(key);
}
}  // namespace

std::string endpoints_file_for(const std::string& qos_file) {
  if (defines_endpoint_profiles(qos_file)) return {};
  namespace fs = std::filesystem;
  const fs::path beside = fs::path(qos_file).parent_path() / kEndpointsFile;
  std::error_code ec;
  if (fs::is_regular_file(beside, ec)) return beside.string();
  return (fs::path(MMT_DEFAULT_QOS_FILE).parent_path() / kEndpointsFile).string();
}

void load_qos_profiles(const std::string& path) {
  load_profiles_file(path);
  if (const std::string endpoints = endpoints_file_for(path); !endpoints.empty()) load_profiles_file(endpoints);
}

Endpoint::Endpoint(Participant& p, fdds::DataWriter* w, fdds::DataReader* r)
    : participant_(&p), writer_(w), reader_(r) {
  if (reader_ != nullptr) {
    listener_ = std::make_unique<LivenessListener>();
    // Only liveliness: data-available stays with the reader's StatusCondition (ReadySet).
    reader_->set_listener(listener_.get(), fdds::StatusMask::liveliness_changed());
  }
}

Endpoint::~Endpoint() { participant_->destroy(writer_, reader_); }

std::string to_string(const EndpointId& id) {
  if (std::all_of(id.begin(), id.end(), [](std::uint8_t b) { return b == 0; })) return "none";
  std::string out;
  char hex[3];
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (i == 12) out += '|';
    std::snprintf(hex, sizeof hex, "%02x", id[i]);
    out += hex;
  }
  return out;
}

std::uint64_t Endpoint::liveliness_losses() const { return listener_ ? listener_->lost.load() : 0; }

EndpointId Endpoint::last_lost_writer() const {
  return listener_ ? listener_->lost_writer.load().value_or(EndpointId{}) : EndpointId{};
}

EndpointId Endpoint::id() const {
  const eprosima::fastrtps::rtps::GUID_t& g = writer_ != nullptr ? writer_->guid() : reader_->guid();
  EndpointId out{};  // the layout of an InstanceHandle_t made from a GUID: prefix, then entity id
  std::copy_n(g.guidPrefix.value, 12, out.begin());
  std::copy_n(g.entityId.value, 4, out.begin() + 12);
  return out;
}

EndpointHealth Endpoint::health() const {
  EndpointHealth h;
  if (writer_ != nullptr) {
    fdds::OfferedDeadlineMissedStatus d;
    writer_->get_offered_deadline_missed_status(d);
    fdds::LivelinessLostStatus l;
    writer_->get_liveliness_lost_status(l);
    h.deadline_missed = static_cast<std::uint64_t>(d.total_count);
    h.liveliness_lost = static_cast<std::uint64_t>(l.total_count);
    return h;
  }
  fdds::RequestedDeadlineMissedStatus d;
  reader_->get_requested_deadline_missed_status(d);
  fdds::LivelinessChangedStatus l;
  reader_->get_liveliness_changed_status(l);
  h.deadline_missed = static_cast<std::uint64_t>(d.total_count);
  h.liveliness_lost = listener_->lost.load();
  h.writers_alive = l.alive_count;
  return h;
}

int Endpoint::matched() const {
  if (writer_ != nullptr) {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  fdds::SubscriptionMatchedStatus s;
  reader_->get_subscription_matched_status(s);
  return s.current_count;
}

template <typename T>
bool Writer<T>::write(const T& sample) {
  return writer_->write(const_cast<T*>(&sample));
}

template <typename T>
bool Reader<T>::take(T& out, EndpointId* writer) {
  fdds::SampleInfo info;
  while (reader_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // skip dispose/unregister notifications
    if (writer != nullptr) {
      for (std::size_t i = 0; i < writer->size(); ++i) (*writer)[i] = info.publication_handle.value[i];
    }
    return true;
  }
  return false;
}

template <typename T>
fdds::StatusCondition& Reader<T>::data_available_condition() {
  auto& c = reader_->get_statuscondition();
  c.set_enabled_statuses(fdds::StatusMask::data_available());
  return c;
}

#define MMT_DDS_INSTANTIATE(T) \
  template class Writer<T>;    \
  template class Reader<T>
MMT_DDS_INSTANTIATE(mmt::msg::SceneInfo);
MMT_DDS_INSTANTIATE(mmt::msg::ObjectDescriptor);
MMT_DDS_INSTANTIATE(mmt::msg::ObjectPose);
MMT_DDS_INSTANTIATE(mmt::msg::OperatorState);
MMT_DDS_INSTANTIATE(mmt::msg::SlaveState);
MMT_DDS_INSTANTIATE(mmt::msg::NodeStatus);
#undef MMT_DDS_INSTANTIATE

Participant::Participant(const std::string& qos_file, int domain, const ParticipantOptions& options)
    : qos_file_(qos_file),
      endpoints_file_(endpoints_file_for(qos_file)),
      bypasses_closed_(options.netem || options.transport != Transport::kProfile || !options.interface_address.empty()) {
  load_qos_profiles(qos_file);
  reannouncer_ = std::make_unique<Reannouncer>([this] {
    // Not while an endpoint is being created (Fast DDS enables it outside its own locks) or deleted.
    std::lock_guard lock(entities_mutex_);
    // Copies: set_qos must not read the very object it replaces.
    const fdds::PublisherQos pub = publisher_->get_qos();
    publisher_->set_qos(pub);
    const fdds::SubscriberQos sub = subscriber_->get_qos();
    subscriber_->set_qos(sub);
  });
  // Only on_participant_discovery, which no status mask gates; every endpoint status stays with its endpoint.
  auto* const listener = reannouncer_.get();
  const auto mask = fdds::StatusMask::none();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile::kParticipant, qos) != ReturnCode_t::RETCODE_OK)
    throw ConfigError("QoS file '" + qos_file + "' has no participant profile '" + profile::kParticipant + "'; " +
                      kFix);
  if (bypasses_closed_ || !options.properties.empty() || !options.discovery_server.empty()) {
    if (bypasses_closed_) {
      // Intraprocess delivery is a process-wide setting; turning it off only costs same-process peers a copy.
      auto lib = eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
      lib.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(lib);
      apply_transport(qos, options, netem_stats_);
    }
    if (!options.discovery_server.empty()) apply_discovery_server(qos, options.discovery_server);
    for (const auto& [name, value] : options.properties) qos.properties().properties().emplace_back(name, value);
    participant_ = factory->create_participant(
        static_cast<fdds::DomainId_t>(domain >= 0 ? domain : profile_domain(qos_file)), qos, listener, mask);
  } else {
    participant_ = domain >= 0
                       ? factory->create_participant_with_profile(static_cast<fdds::DomainId_t>(domain),
                                                                  profile::kParticipant, listener, mask)
                       : factory->create_participant_with_profile(profile::kParticipant, listener, mask);
  }
  if (participant_ == nullptr)
    throw RuntimeError("could not create the DDS participant from profile '" + std::string(profile::kParticipant) +
                       "' in '" + qos_file + "'" +
                       [] {
                         const std::string said = recent_dds_messages();
                         return said.empty() ? std::string() : " (Fast DDS: " + said + ")";
                       }());
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->set_listener(nullptr);  // the listener is freed with this object
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw RuntimeError("could not create the DDS publisher/subscriber");
  }
  reannouncer_->arm();
}

Participant::~Participant() {
  participant_->set_listener(nullptr);
  reannouncer_->stop();
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

int Participant::domain_id() const { return static_cast<int>(participant_->get_domain_id()); }

std::uint64_t Participant::reannouncements() const { return reannouncer_->count(); }

std::string Participant::register_type_support(fdds::TopicDataType* type) {
  fdds::TypeSupport support(type);
  const std::string name = support.get_type_name();
  if (participant_->find_type(name).empty()) support.register_type(participant_);
  return name;
}

fdds::Topic* Participant::topic_for(const std::string& name, const std::string& type) {
  for (auto* t : topics_)
    if (t->get_name() == name) return t;
  auto* t = participant_->create_topic(name, type, fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw RuntimeError("could not create DDS topic '" + name + "' of type " + type);
  topics_.push_back(t);
  return t;
}

std::string Participant::where() const {
  if (endpoints_file_.empty()) return "QoS file '" + qos_file_ + "' has";
  return "QoS files '" + qos_file_ + "' and '" + endpoints_file_ + "' have";
}

fdds::DataWriter* Participant::create_writer(const std::string& topic, const std::string& type,
                                             const std::string& profile, int ownership_strength) {
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
    throw ConfigError(where() + " no data_writer profile '" + profile + "'; " + kFix);
  if (ownership_strength >= 0) qos.ownership_strength().value = static_cast<std::uint32_t>(ownership_strength);
  if (bypasses_closed_) qos.data_sharing().off();
  fdds::DataWriter* w = nullptr;
  {
    std::lock_guard lock(entities_mutex_);
    w = publisher_->create_datawriter(topic_for(topic, type), qos);
  }
  reannouncer_->schedule();  // its first announcement may be lost like any other
  if (w == nullptr)
    throw ConfigError("could not create the writer for " + topic + " from profile '" + profile + "' in '" +
                      qos_file_ + "' (inconsistent QoS?)");
  return w;
}

fdds::DataReader* Participant::create_reader(const std::string& topic, const std::string& type,
                                             const std::string& profile) {
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK)
    throw ConfigError(where() + " no data_reader profile '" + profile + "'; " + kFix);
  if (bypasses_closed_) qos.data_sharing().off();
  fdds::DataReader* r = nullptr;
  {
    std::lock_guard lock(entities_mutex_);
    r = subscriber_->create_datareader(topic_for(topic, type), qos);
  }
  reannouncer_->schedule();
  if (r == nullptr)
    throw ConfigError("could not create the reader for " + topic + " from profile '" + profile + "' in '" +
                      qos_file_ + "' (inconsistent QoS?)");
  return r;
}

void Participant::destroy(fdds::DataWriter* w, fdds::DataReader* r) {
  std::lock_guard lock(entities_mutex_);
  if (w != nullptr) publisher_->delete_datawriter(w);
  if (r != nullptr) subscriber_->delete_datareader(r);
}

ReadySet::ReadySet() : waitset_(std::make_unique<fdds::WaitSet>()) {}
ReadySet::~ReadySet() = default;

void ReadySet::attach_condition(fdds::StatusCondition& c) { waitset_->attach_condition(c); }

bool ReadySet::wait(double timeout_s) {
  fdds::ConditionSeq active;
  const auto sec = static_cast<int32_t>(timeout_s);
  const auto nsec = static_cast<uint32_t>((timeout_s - sec) * 1e9);
  return waitset_->wait(active, eprosima::fastrtps::Duration_t(sec, nsec)) == ReturnCode_t::RETCODE_OK;
}

}  // namespace mmt::dds
