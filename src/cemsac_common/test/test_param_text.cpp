// paramTypeName names each value type of a ROS parameter; a stand-in for XmlRpc::XmlRpcValue
// with the same enumerators (the nodes' own tests see the wording with real parameters:
// test_bad_config, the env server's bad-parameter test).
#include <gtest/gtest.h>

#include <string>

#include "cemsac_common/param_text.hpp"

namespace {

struct FakeValue {
  enum Type {
    TypeInvalid,
    TypeBoolean,
    TypeInt,
    TypeDouble,
    TypeString,
    TypeDateTime,
    TypeBase64,
    TypeArray,
    TypeStruct
  };
  Type type;
  Type getType() const { return type; }
};

}  // namespace

TEST(ParamText, NamesEveryTypeAParameterCanHave) {
  using cemsac::common::paramTypeName;
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeBoolean})), "a boolean");
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeInt})), "an integer");
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeDouble})), "a number");
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeString})), "a string");
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeArray})), "a list");
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeStruct})), "a dictionary");
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeBase64})), "an unsupported value");
  EXPECT_EQ(std::string(paramTypeName(FakeValue{FakeValue::TypeInvalid})), "an unsupported value");
}
