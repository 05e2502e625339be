#include "core/input_error.h"

#include <gtest/gtest.h>

namespace frlq {
namespace {

TEST(InputErrorTest, MessageNamesFileLineKeyValueAndExpectation) {
  const InputError error("problems/x/model.yaml", "masses.carriage.mass_kg", "-1",
                         "a positive number", 12);
  EXPECT_STREQ(error.what(),
               "problems/x/model.yaml:12: 'masses.carriage.mass_kg' = '-1': expected a positive "
               "number");
  EXPECT_EQ(error.line(), 12);
}

TEST(InputErrorTest, MissingKeyIsSaidSo) {
  const InputError error("c.yaml", "spec.travel_m", "", "a value (required key)", 3);
  EXPECT_STREQ(error.what(), "c.yaml:3: 'spec.travel_m' is missing or empty: expected a value "
                             "(required key)");
}

TEST(ContractErrorTest, RequireThrowsInReleaseToo) {
  EXPECT_THROW(Require(false, "x"), ContractError);
  EXPECT_NO_THROW(Require(true, "x"));
}

}  // namespace
}  // namespace frlq
