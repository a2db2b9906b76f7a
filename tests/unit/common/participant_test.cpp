#include "common/dds/participant.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <set>
#include <unistd.h>
#include <fstream>
#include <thread>

#include <fastrtps/attributes/ParticipantAttributes.h>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "common/dds/names.hpp"
#include "common/dds/qos_check.hpp"
#include "common/error.hpp"
#include "tests/support/expect_error.hpp"
#include "tests/support/unit_domains.hpp"
#include "tests/support/wait_for.hpp"

namespace mmt::dds {
namespace {

constexpr int kTestDomain = test::unit_domain::kProfileChecks;  // profile loading: no samples exchanged
const std::string kRepoQos = std::string(MMT_SOURCE_DIR) + "/qos/mmt.xml";

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("mmt_qos_test_" + std::to_string(::getpid()) + name);
  std::ofstream(path) << text;
  return path.string();
}

using test::expect_config_error;

TEST(QosLoading, MissingFileIsAConfigErrorNamingTheFile) {
  expect_config_error([] { load_qos_profiles("/nonexistent/mmt.xml"); }, "'/nonexistent/mmt.xml' does not exist");
}

TEST(QosLoading, MalformedFileIsAConfigError) {
  const auto path = write_temp("bad.xml", "<dds><profiles><participant profile_name=\"x\"><rtps>");
  expect_config_error([&] { load_qos_profiles(path); }, "is not valid Fast DDS 2.9 XML");
}

TEST(QosLoading, UnknownElementRejectsTheFile) {
  // Fast DDS 2.9 wants history under <topic>; under <qos> it is an error (reference/fastdds-2.9-facts.md).
  const auto path = write_temp("history.xml",
                               "<dds><profiles><data_writer profile_name=\"hw\"><qos><history><kind>KEEP_LAST</kind>"
                               "</history></qos></data_writer></profiles></dds>");
  // Our error quotes what Fast DDS's parser said (it used to be printed, coloured, above an error pointing at it).
  expect_config_error([&] { load_qos_profiles(path); }, "is not valid Fast DDS 2.9 XML (Fast DDS: XMLPARSER: ");
}

TEST(QosLoading, FileWithoutTheParticipantProfileIsAConfigError) {
  const auto path = write_temp("noparticipant.xml",
                               "<dds><profiles><data_writer profile_name=\"only_a_writer\"><qos><reliability><kind>"
                               "BEST_EFFORT</kind></reliability></qos></data_writer></profiles></dds>");
  expect_config_error([&] { Participant p(path, kTestDomain); }, "has no participant profile 'mmt_participant'");
}

TEST(QosLoading, UnknownEndpointProfileIsAConfigError) {
  Participant p(kRepoQos, kTestDomain);
  expect_config_error([&] { p.make_writer<mmt::msg::ObjectPose>(topic::kPoses, "no_such_writer"); },
                      "no data_writer profile 'no_such_writer'");
  expect_config_error([&] { p.make_reader<mmt::msg::ObjectPose>(topic::kPoses, "no_such_reader"); },
                      "no data_reader profile 'no_such_reader'");
}

TEST(QosLoading, ResolveOrderIsCliThenEnvironmentThenFallback) {
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/from/env.xml", 1);
  EXPECT_EQ(resolve_qos_file("/from/cli.xml", "/fallback.xml"), "/from/cli.xml");
  EXPECT_EQ(std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"), nullptr);  // cleared: Fast DDS must not load it too
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/from/env.xml", 1);
  EXPECT_EQ(resolve_qos_file("", "/fallback.xml"), "/from/env.xml");
  EXPECT_EQ(resolve_qos_file("", "/fallback.xml"), "/fallback.xml");
}

TEST(Participant, RepoProfilesProvideEveryNamedEndpoint) {
  Participant p(kRepoQos, kTestDomain);
  EXPECT_EQ(p.domain_id(), kTestDomain);
  EXPECT_EQ(p.endpoints_file(), std::string(MMT_SOURCE_DIR) + "/qos/endpoints.xml");
  EXPECT_NO_THROW({
    auto a = p.make_writer<mmt::msg::SceneInfo>(topic::kScene, profile::kSceneWriter);
    auto b = p.make_reader<mmt::msg::SceneInfo>(topic::kScene, profile::kSceneReader);
    auto c = p.make_writer<mmt::msg::ObjectDescriptor>(topic::kObjects, profile::kObjectsWriter);
    auto d = p.make_reader<mmt::msg::ObjectDescriptor>(topic::kObjects, profile::kObjectsReader);
    auto e = p.make_writer<mmt::msg::ObjectPose>(topic::kPoses, profile::kPosesWriter);
    auto f = p.make_reader<mmt::msg::ObjectPose>(topic::kPoses, profile::kPosesReader);
    auto g = p.make_writer<mmt::msg::OperatorState>(topic::kOperator, profile::kOperatorWriter);
    auto h = p.make_reader<mmt::msg::OperatorState>(topic::kOperator, profile::kOperatorReader);
    auto i = p.make_writer<mmt::msg::SlaveState>(topic::kSlave, profile::kSlaveWriter);
    auto j = p.make_reader<mmt::msg::SlaveState>(topic::kSlave, profile::kSlaveReader);
    auto k = p.make_writer<mmt::msg::NodeStatus>(topic::kStatus, profile::kStatusWriter);
    auto l = p.make_reader<mmt::msg::NodeStatus>(topic::kStatus, profile::kStatusReader);
  });
}

// Every shipped profiles file, loaded as the executables load it (one process each: Fast DDS refuses a second
// transport of the same id), gives the participant profile and, from qos/endpoints.xml beside it, every named
// endpoint profile. Only loaded, not used: a participant from lan.xml would send off this host, and secure.xml is
// scripts/make-security.sh's template. compose.xml is not even loaded: its unicast peers are the compose service
// names, which resolve only inside the containers (tests/integration/network_test.cpp parses it).
class EveryProfileFile : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryProfileFile, ProvidesTheParticipantAndEveryNamedEndpoint) {
  namespace xml = eprosima::fastrtps::xmlparser;
  const std::string file = std::string(MMT_SOURCE_DIR) + "/qos/" + GetParam();
  EXPECT_FALSE(defines_endpoint_profiles(file)) << "the endpoint profiles' one home is qos/endpoints.xml";
  EXPECT_EQ(endpoints_file_for(file), std::string(MMT_SOURCE_DIR) + "/qos/endpoints.xml");
  const bool compose = std::string(GetParam()) == "compose.xml";
  load_qos_profiles(compose ? endpoints_file_for(file) : file);
  if (!compose) {
    eprosima::fastrtps::ParticipantAttributes participant;
    EXPECT_EQ(xml::XMLProfileManager::fillParticipantAttributes(profile::kParticipant, participant),
              xml::XMLP_ret::XML_OK);
  }
  for (const char* w : profile::kWriters) {
    eprosima::fastrtps::PublisherAttributes a;
    EXPECT_EQ(xml::XMLProfileManager::fillPublisherAttributes(w, a, false), xml::XMLP_ret::XML_OK) << w;
  }
  for (const char* r : profile::kReaders) {
    eprosima::fastrtps::SubscriberAttributes a;
    EXPECT_EQ(xml::XMLProfileManager::fillSubscriberAttributes(r, a, false), xml::XMLP_ret::XML_OK) << r;
  }
}

INSTANTIATE_TEST_SUITE_P(Qos, EveryProfileFile,
                         ::testing::Values("mmt.xml", "lan.xml", "wan.xml", "compose.xml", "secure.xml"));

// A --qos file of one's own that defines endpoint profiles is complete: nothing is loaded beside it. One without
// them gets endpoints.xml beside it, or the source tree's.
TEST(QosLoading, EndpointProfilesComeFromBesideTheFileUnlessItHasItsOwn) {
  const auto own = write_temp("own.xml",
                              "<dds><profiles><data_writer profile_name=\"w\"><qos><reliability><kind>BEST_EFFORT"
                              "</kind></reliability></qos></data_writer></profiles></dds>");
  EXPECT_EQ(endpoints_file_for(own), "");
  const auto dir = std::filesystem::temp_directory_path() / ("mmt_qos_beside_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string participant_only = (dir / "site.xml").string();
  std::ofstream(participant_only) << "<dds><profiles><participant profile_name=\"p\"/></profiles></dds>";
  EXPECT_EQ(endpoints_file_for(participant_only), std::string(MMT_SOURCE_DIR) + "/qos/endpoints.xml");
  std::ofstream(dir / "endpoints.xml") << "<dds><profiles/></dds>";
  EXPECT_EQ(endpoints_file_for(participant_only), (dir / "endpoints.xml").string());
  std::filesystem::remove_all(dir);
}

TEST(Participant, TransientLocalObjectsReachALateReaderPerKey) {
  Participant pub(kRepoQos, test::unit_domain::kTransientLocal);
  Participant sub(kRepoQos, test::unit_domain::kTransientLocal);
  auto w = pub.make_writer<mmt::msg::ObjectDescriptor>(topic::kObjects, profile::kObjectsWriter);
  for (std::uint32_t id = 1; id <= 20; ++id) {  // more than Fast DDS's default max_instances of 10
    mmt::msg::ObjectDescriptor d;
    d.object_id(id);
    d.name("box" + std::to_string(id));
    ASSERT_TRUE(w->write(d));
  }
  auto r = sub.make_reader<mmt::msg::ObjectDescriptor>(topic::kObjects, profile::kObjectsReader);
  std::set<std::uint32_t> seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  mmt::msg::ObjectDescriptor d;
  while (seen.size() < 20 && std::chrono::steady_clock::now() < deadline) {
    while (r->take(d)) seen.insert(d.object_id());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(seen.size(), 20u);
}

// True when the datagram carries an RTPS DATA submessage from the writer whose entity id is `writer` with a
// sequence number <= max_seq (RTPS 2.x wire layout: 20-byte header, then submessages).
bool carries_data(const unsigned char* b, std::size_t n, const std::array<unsigned char, 4>& writer,
                  std::int64_t max_seq) {
  constexpr unsigned char kData = 0x15;
  for (std::size_t i = 20; i + 4 <= n;) {
    const bool little = (b[i + 1] & 1) != 0;
    const auto u16 = [&](std::size_t k) { return little ? b[k] | b[k + 1] << 8 : b[k] << 8 | b[k + 1]; };
    const auto u32 = [&](std::size_t k) {
      return little ? std::uint32_t(u16(k)) | std::uint32_t(u16(k + 2)) << 16
                    : std::uint32_t(u16(k)) << 16 | std::uint32_t(u16(k + 2));
    };
    const std::size_t body = i + 4;
    if (b[i] == kData && body + 20 <= n && std::equal(writer.begin(), writer.end(), b + body + 8)) {
      const std::int64_t seq = std::int64_t(std::int32_t(u32(body + 12))) << 32 | u32(body + 16);
      if (seq <= max_seq) return true;
    }
    const std::size_t length = static_cast<std::size_t>(u16(i + 2));
    if (length == 0) break;  // the last submessage runs to the end of the datagram
    i = body + length;
  }
  return false;
}

using test::wait_for;

// Fast DDS would resend the reader's first announcement (sequence number 1 of the SEDP subscriptions writer)
// forever, and the emulator drops it every time: only a fresh announcement can make the writer match.
TEST(Participant, ReannouncingRepairsAnEndpointAnnouncementThatIsAlwaysLost) {
  constexpr std::array<unsigned char, 4> kSedpSubscriptionsWriter{0x00, 0x00, 0x04, 0xc2};
  ParticipantOptions lossy;
  lossy.netem = netem::parse_netem_spec("delay 0ms");
  lossy.drop_if = [&](const unsigned char* b, std::size_t n) {
    return carries_data(b, n, kSedpSubscriptionsWriter, 1);
  };
  Participant pub(kRepoQos, test::unit_domain::kReannouncing, lossy);
  ParticipantOptions plain;
  plain.netem = netem::parse_netem_spec("delay 0ms");
  Participant sub(kRepoQos, test::unit_domain::kReannouncing, plain);
  auto w = pub.make_writer<mmt::msg::ObjectPose>(topic::kPoses, profile::kPosesWriter);
  auto r = sub.make_reader<mmt::msg::ObjectPose>(topic::kPoses, profile::kPosesReader);
  EXPECT_TRUE(wait_for([&] { return w->matched() == 1; }, std::chrono::seconds(6)));
  EXPECT_GE(pub.netem_stats()->dropped.load(), 1u) << "the lost announcement never came";
  EXPECT_GE(sub.reannouncements(), 1u);
  EXPECT_TRUE(wait_for([&] { return r->matched() == 1; }, std::chrono::seconds(1)));
}

}  // namespace
}  // namespace mmt::dds
