// Both executables: help exits 0, bad usage and bad QoS configuration exit 2 with a message naming the input.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/process.hpp"

namespace mmt::test {
namespace {

const std::string kControlled = MMT_CONTROLLED_BIN;
const std::string kMaster = MMT_MASTER_BIN;

class ExitCodes : public ::testing::TestWithParam<std::string> {};

TEST_P(ExitCodes, HelpExitsZeroAndListsTheCommonOptions) {
  const auto r = run_process({GetParam(), "--help"}, 20);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* opt : {"--duration", "--qos", "--summary-json", "--domain"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
}

TEST_P(ExitCodes, UnknownOptionExitsTwo) {
  const auto r = run_process({GetParam(), "--no-such-option"}, 20);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option --no-such-option"), std::string::npos) << r.output;
}

TEST_P(ExitCodes, OutOfRangeValueExitsTwo) {
  const auto r = run_process({GetParam(), "--duration", "-5"}, 20);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--duration"), std::string::npos) << r.output;
}

TEST_P(ExitCodes, MissingQosFileExitsTwo) {
  const auto r = run_process({GetParam(), "--duration", "1", "--qos", "/nonexistent/q.xml"}, 20);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("'/nonexistent/q.xml' does not exist"), std::string::npos) << r.output;
}

TEST_P(ExitCodes, MissingQosFileFromTheEnvironmentExitsTwo) {
  const auto r = run_process({GetParam(), "--duration", "1"}, 20, {"FASTRTPS_DEFAULT_PROFILES_FILE=/nonexistent/env.xml"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent/env.xml"), std::string::npos) << r.output;
}

// An output that could not be written is found at start (exit 2), not after the run with its results lost.
TEST_P(ExitCodes, UnwritableSummaryIsRefusedAtStart) {
  for (const char* path : {"/nonexistent/s.json", "/proc/s.json"}) {
    const auto r = run_process({GetParam(), "--duration", "30", "--summary-json", path}, 20);
    EXPECT_EQ(r.exit_code, 2) << path << ": " << r.output;
    EXPECT_NE(r.output.find("--summary-json"), std::string::npos) << r.output;
    EXPECT_FALSE(r.timed_out) << "the run started instead";
  }
}

TEST_P(ExitCodes, MalformedQosFileExitsTwo) {
  const std::string dir = make_temp_dir("qos");
  std::ofstream(dir + "/bad.xml") << "<dds><profiles><participant profile_name=";
  const auto r = run_process({GetParam(), "--duration", "1", "--qos", dir + "/bad.xml"}, 20);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("is not well-formed XML"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.xml"), std::string::npos) << r.output;
}

TEST_P(ExitCodes, QosFileWithoutOurProfilesExitsTwo) {
  const std::string dir = make_temp_dir("qos");
  std::ofstream(dir + "/other.xml")
      << "<dds><profiles><participant profile_name=\"somebody_else\"><rtps/></participant></profiles></dds>";
  const auto r = run_process({GetParam(), "--duration", "1", "--qos", dir + "/other.xml"}, 20);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no participant profile 'mmt_participant'"), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(BothDomains, ExitCodes, ::testing::Values(kControlled, kMaster),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           return p.index == 0 ? "controlled" : "master";
                         });

}  // namespace
}  // namespace mmt::test
