#include "common/dds/qos_check.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/expect_error.hpp"

namespace mmt::dds {
namespace {

std::string write(const std::string& name, const std::string& xml) {
  const std::string p = (std::filesystem::temp_directory_path() / ("mmt_qos_check_" + name + ".xml")).string();
  std::ofstream(p) << xml;
  return p;
}

const std::string kHead = R"(<?xml version="1.0"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <participant profile_name="mmt_participant">
)";
const std::string kTail = "  </participant>\n</profiles></dds>\n";

// Fast DDS 2.9 ignores an unknown element directly under <participant> and refuses one in <rtps> without naming
// it: both are named here, with the line and what Fast DDS reads there.
TEST(QosCheck, UnknownElementsInAParticipantAreNamedWithTheirLine) {
  test::expect_config_error(
      [] { check_qos_elements(write("participant", kHead + "    <domainId>3</domainId>\n    <domian>4</domian>\n" + kTail)); },
      "line 5: <participant profile_name=\"mmt_participant\"> has an unknown element <domian>; Fast DDS 2.9 reads "
      "there: domainId, rtps");
  test::expect_config_error(
      [] { check_qos_elements(write("rtps", kHead + "    <rtps>\n      <nmae>x</nmae>\n    </rtps>\n" + kTail)); },
      "<participant profile_name=\"mmt_participant\">'s <rtps> has an unknown element <nmae>");
}

TEST(QosCheck, TheShippedProfilesPassAndAMissingFileIsLeftToTheLoader) {
  for (const char* f : {"mmt.xml", "lan.xml", "wan.xml", "compose.xml"})
    EXPECT_NO_THROW(check_qos_elements(std::string(MMT_SOURCE_DIR) + "/qos/" + f)) << f;
  EXPECT_NO_THROW(check_qos_elements("/nonexistent/q.xml"));
}

// A file cut short made Fast DDS say "Error opening" of a file that is there: it is named as not well-formed.
TEST(QosCheck, ACutShortFileIsNamedAsNotWellFormed) {
  const std::string cut = write("malformed", "<dds><profiles><participant profile_name=");
  test::expect_config_error([&] { check_qos_elements(cut); }, "QoS file '" + cut + "' is not well-formed XML");
  test::expect_config_error([&] { check_qos_elements(cut); }, "is it cut short?");
}

// qos/secure.xml is make-security.sh's template: given as it is, the fix is named, not "cannot read @SECURITY_DIR@".
TEST(QosCheck, TheSecuredTemplateItselfNamesMakeSecurity) {
  test::expect_config_error([] { check_qos_elements(std::string(MMT_SOURCE_DIR) + "/qos/secure.xml"); },
                            "run scripts/make-security.sh DIR, then give --qos DIR/master.xml");
}

}  // namespace
}  // namespace mmt::dds
