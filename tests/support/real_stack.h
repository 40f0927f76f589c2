// The real stack for tests (ctest label `real`): the prefix of
// KICKOFF_RCSS_PREFIX (../shared/rcss/build.sh PREFIX), and a fixture for
// tests that play the Cyrus2DBase variant of integrations/cyrus2dbase: it
// builds the variant once per suite (at once when it is built already) and
// skips, saying why, when the prefix is unset.
#ifndef KICKOFF_TESTS_SUPPORT_REAL_STACK_H_
#define KICKOFF_TESTS_SUPPORT_REAL_STACK_H_

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {

// KICKOFF_RCSS_PREFIX, or "" when it is unset.
inline std::string RealPrefix() {
  const char* p = std::getenv("KICKOFF_RCSS_PREFIX");
  return p == nullptr ? "" : p;
}

class CyrusVariantTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (RealPrefix().empty()) {
      return;
    }
    build_ = RunCommand({"sh", SourcePath("integrations/cyrus2dbase/build.sh"), RealPrefix(), "2"},
                        {}, std::chrono::seconds(1800));
  }
  void SetUp() override {
    if (RealPrefix().empty()) {
      GTEST_SKIP() << "KICKOFF_RCSS_PREFIX is not set: these tests build the Cyrus2DBase "
                      "variant against the librcsc there and play it (../shared/rcss/build.sh)";
    }
    ASSERT_EQ(build_.code, 0) << build_.out << build_.err;
  }
  static inline CommandOutput build_;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_REAL_STACK_H_
