// Guards against errors that lose their kind on the way through Result, or a cancellation
// that is not recognisable as one.
#include "peduncle/core/base/Error.h"

#include <gtest/gtest.h>

#include <string>

using namespace peduncle;

namespace {

TEST(Error, CancelledHasItsKindAndAReasonForPeople) {
  const auto e = core::Error::cancelled("a.ply");
  EXPECT_TRUE(e.isCancelled());
  EXPECT_EQ(e.kind, core::ErrorKind::Cancelled);
  EXPECT_EQ(e.message(), "a.ply: cancelled");
  EXPECT_EQ(core::Error::cancelled().message(), "cancelled");
  EXPECT_FALSE(core::Error("a.ply", "cancelled", core::ErrorKind::Io).isCancelled());
}

TEST(Error, KindNamesAndResultsCarryTheKind) {
  EXPECT_STREQ(core::errorKindName(core::ErrorKind::Io), "io");
  EXPECT_STREQ(core::errorKindName(core::ErrorKind::Format), "format");
  EXPECT_STREQ(core::errorKindName(core::ErrorKind::Invalid), "invalid");
  EXPECT_STREQ(core::errorKindName(core::ErrorKind::Unsupported), "unsupported");
  EXPECT_STREQ(core::errorKindName(core::ErrorKind::Cancelled), "cancelled");
  EXPECT_STREQ(core::errorKindName(core::ErrorKind::Internal), "internal");
  core::Result<int> r = core::Error{"m.model", "damaged", core::ErrorKind::Format};
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, core::ErrorKind::Format);
  try {
    (void)r.value();
    FAIL() << "value() of an error must throw";
  } catch (const core::ErrorException& e) {
    EXPECT_EQ(e.error().kind, core::ErrorKind::Format);
    EXPECT_STREQ(e.what(), "m.model: damaged");
  }
}

}  // namespace
