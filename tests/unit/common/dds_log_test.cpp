// Fast DDS's own warnings reach our log once per distinct message and then at each power of ten with a count, so
// a warning Fast DDS repeats many times a second does not flood stderr.
#include "common/dds/dds_log.hpp"

#include <fastdds/dds/log/Log.hpp>
#include <gtest/gtest.h>

#include <string>

namespace mmt::dds {
namespace {

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(DdsLog, ARepeatedWarningIsPrintedOnceAndThenAtPowersOfTen) {
  install_dds_log();
  namespace flog = eprosima::fastdds::dds;
  testing::internal::CaptureStderr();
  for (int i = 0; i < 120; ++i) flog::Log::QueueLog("mmt-test-repeated warning", flog::Log::Context{"f", 1, "fn", "TEST"}, flog::Log::Kind::Warning);
  flog::Log::QueueLog("mmt-test-other warning", flog::Log::Context{"f", 1, "fn", "TEST"}, flog::Log::Kind::Warning);
  flog::Log::Flush();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(count_of(err, "mmt-test-repeated warning"), 3) << err;  // the 1st, 10th and 100th
  EXPECT_EQ(count_of(err, "(100 times so far)"), 1) << err;
  EXPECT_EQ(count_of(err, "mmt-test-other warning"), 1) << err;
}

// The remote writers' answer to our re-announced readers (Participant's Reannouncer), printed in nearly every run
// of issue 41's probe, is not shown: the writer already has the reader and updates it, as meant.
TEST(DdsLog, TheEchoOfOurReannouncedReadersIsNotShown) {
  install_dds_log();
  namespace flog = eprosima::fastdds::dds;
  testing::internal::CaptureStderr();
  flog::Log::QueueLog("Attempting to add existing reader, updating information.",
                      flog::Log::Context{"f", 1, "fn", "RTPS_WRITER"}, flog::Log::Kind::Warning);
  flog::Log::QueueLog("mmt-test-after-echo warning", flog::Log::Context{"f", 1, "fn", "TEST"}, flog::Log::Kind::Warning);
  flog::Log::Flush();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(count_of(err, "Attempting to add existing reader"), 0) << err;
  EXPECT_EQ(count_of(err, "mmt-test-after-echo warning"), 1) << err;  // other warnings still shown
}

}  // namespace
}  // namespace mmt::dds
