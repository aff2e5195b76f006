// install_stop_handlers (surf_run's Ctrl-C / SIGTERM): the first signal only sets the request and puts the default
// action back, so a second one ends the process as usual; SIGPIPE is ignored. surf_run's use of it (a checkpoint
// at the step where the signal came, a resume byte-identical to the whole run) is checked end to end by
// test/scripts/run_interrupt_test.py.
#include "surf/common/stop_request.h"

#include <gtest/gtest.h>
#include <signal.h>

namespace surf {
namespace {

void (*disposition(int signal))(int) {
  struct sigaction now;
  sigaction(signal, nullptr, &now);
  return now.sa_handler;
}

TEST(StopRequest, TheFirstSignalAsksTheSecondIsTheDefault) {
  clear_stop_request();
  install_stop_handlers();
  EXPECT_FALSE(stop_requested());
  EXPECT_EQ(stop_signal(), 0);
  void (*installed)(int) = disposition(SIGINT);
  EXPECT_NE(installed, SIG_DFL);
  EXPECT_EQ(disposition(SIGTERM), installed);
  EXPECT_EQ(disposition(SIGPIPE), SIG_IGN);

  ASSERT_EQ(raise(SIGTERM), 0);  // the process goes on: only the request is set
  EXPECT_TRUE(stop_requested());
  EXPECT_EQ(stop_signal(), SIGTERM);
  EXPECT_EQ(disposition(SIGTERM), SIG_DFL) << "a second SIGTERM must end the process";
  EXPECT_EQ(disposition(SIGINT), installed) << "SIGINT still asks politely";

  clear_stop_request();
  EXPECT_FALSE(stop_requested());
  ASSERT_EQ(raise(SIGINT), 0);
  EXPECT_EQ(stop_signal(), SIGINT);
  EXPECT_EQ(disposition(SIGINT), SIG_DFL);

  clear_stop_request();
  signal(SIGPIPE, SIG_DFL);
}

}  // namespace
}  // namespace surf
