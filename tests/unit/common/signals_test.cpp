#include "common/signals.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>

namespace mmt {
namespace {

// Outside the guard a signal is a stop request that the program polls; inside it (a blocking import that polls
// nothing), the signal ends the process as it would without our handler; after it, the handler is back.
TEST(SignalsDeathTest, InsideDefaultStopSignalsASignalEndsTheProcess) {
  EXPECT_EXIT(
      {
        install_stop_signals();
        const DefaultStopSignals guard;
        std::raise(SIGTERM);
        std::exit(0);
      },
      ::testing::KilledBySignal(SIGTERM), "");
  EXPECT_EXIT(
      {
        install_stop_signals();
        { const DefaultStopSignals guard; }
        std::raise(SIGINT);
        std::exit(stop_requested() ? 3 : 4);
      },
      ::testing::ExitedWithCode(3), "");
}

// A stop requested just before the guard (the signal came between two polls) is not lost inside it.
TEST(SignalsDeathTest, AStopRequestedBeforeTheGuardEndsTheProcess) {
  EXPECT_EXIT(
      {
        install_stop_signals();
        std::raise(SIGINT);
        const DefaultStopSignals guard;
        std::exit(0);
      },
      ::testing::KilledBySignal(SIGTERM), "");
}

}  // namespace
}  // namespace mmt
