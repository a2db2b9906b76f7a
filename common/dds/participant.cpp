#include "common/dds/participant.hpp"

#include <cstdlib>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>

#include "common/dds/names.hpp"
#include "common/error.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace mmt::dds {
namespace {
constexpr const char* kProfilesEnv = "FASTRTPS_DEFAULT_PROFILES_FILE";
const char* kFix = "pass --qos with a valid Fast DDS profiles file (the default is the repo's qos/mmt.xml)";
}  // namespace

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

void load_qos_profiles(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  const std::string key = std::filesystem::weakly_canonical(path).string();
  if (loaded.count(key) != 0) return;
  if (!std::filesystem::is_regular_file(path))
    throw ConfigError("QoS file '" + path + "' does not exist or is not a file; " + kFix);
  if (!std::ifstream(path).good()) throw ConfigError("QoS file '" + path + "' cannot be read; " + kFix);
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK)
    throw ConfigError("QoS file '" + path +
                      "' is not valid Fast DDS 2.9 XML (the XMLPARSER message above names the bad element); " + kFix);
  loaded.insert(key);
}

Endpoint::Endpoint(Participant& p, fdds::DataWriter* w, fdds::DataReader* r)
    : participant_(&p), writer_(w), reader_(r) {}

Endpoint::~Endpoint() { participant_->destroy(writer_, reader_); }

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
bool Reader<T>::take(T& out) {
  fdds::SampleInfo info;
  while (reader_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) return true;  // skip dispose/unregister notifications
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
MMT_DDS_INSTANTIATE(mmt::msg::NodeStatus);
#undef MMT_DDS_INSTANTIATE

Participant::Participant(const std::string& qos_file, int domain) : qos_file_(qos_file) {
  load_qos_profiles(qos_file);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile::kParticipant, qos) != ReturnCode_t::RETCODE_OK)
    throw ConfigError("QoS file '" + qos_file + "' has no participant profile '" + profile::kParticipant + "'; " +
                      kFix);
  participant_ = domain >= 0
                     ? factory->create_participant_with_profile(static_cast<fdds::DomainId_t>(domain),
                                                                profile::kParticipant)
                     : factory->create_participant_with_profile(profile::kParticipant);
  if (participant_ == nullptr)
    throw RuntimeError("could not create the DDS participant from profile '" + std::string(profile::kParticipant) +
                       "' in '" + qos_file + "' (see the Fast DDS message above)");
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw RuntimeError("could not create the DDS publisher/subscriber");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

int Participant::domain_id() const { return static_cast<int>(participant_->get_domain_id()); }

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

fdds::DataWriter* Participant::create_writer(const std::string& topic, const std::string& type,
                                             const std::string& profile) {
  fdds::DataWriterQos probe;
  if (publisher_->get_datawriter_qos_from_profile(profile, probe) != ReturnCode_t::RETCODE_OK)
    throw ConfigError("QoS file '" + qos_file_ + "' has no data_writer profile '" + profile + "'; " + kFix);
  auto* w = publisher_->create_datawriter_with_profile(topic_for(topic, type), profile);
  if (w == nullptr)
    throw ConfigError("could not create the writer for " + topic + " from profile '" + profile + "' in '" +
                      qos_file_ + "' (inconsistent QoS?)");
  return w;
}

fdds::DataReader* Participant::create_reader(const std::string& topic, const std::string& type,
                                             const std::string& profile) {
  fdds::DataReaderQos probe;
  if (subscriber_->get_datareader_qos_from_profile(profile, probe) != ReturnCode_t::RETCODE_OK)
    throw ConfigError("QoS file '" + qos_file_ + "' has no data_reader profile '" + profile + "'; " + kFix);
  auto* r = subscriber_->create_datareader_with_profile(topic_for(topic, type), profile);
  if (r == nullptr)
    throw ConfigError("could not create the reader for " + topic + " from profile '" + profile + "' in '" +
                      qos_file_ + "' (inconsistent QoS?)");
  return r;
}

void Participant::destroy(fdds::DataWriter* w, fdds::DataReader* r) {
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
