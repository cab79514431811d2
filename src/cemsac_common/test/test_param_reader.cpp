// The strict parameter reader over a map of values (no ROS, no master): what each getter takes
// and refuses, the one wording of a wrong type, of a range and of an unknown key. The nodes' own
// tests see the same words through real parameters (test_bad_config, test_evaluate,
// test_env_server_bad_config, test_view_bad_param).
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <memory>
#include <string>

#include "cemsac_common/param_reader.hpp"

namespace {

using cemsac::common::ParamReader;
using cemsac::common::ParamSource;
using cemsac::common::ParamValue;

class MapSource : public ParamSource {
 public:
  explicit MapSource(std::map<std::string, ParamValue> values) : values_(std::move(values)) {}
  std::optional<ParamValue> get(const std::string& key) const override {
    auto it = values_.find(key);
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }
  std::vector<std::string> keys() const override {
    std::vector<std::string> k;
    for (const auto& [key, value] : values_) k.push_back(key);
    return k;
  }

 private:
  std::map<std::string, ParamValue> values_;
};

ParamReader readerOf(std::map<std::string, ParamValue> values) {
  return ParamReader(std::make_unique<MapSource>(std::move(values)), "test_node", "test_node --help");
}

// The message of what `f` throws (std::invalid_argument), "" when it throws nothing.
template <class F>
std::string messageOf(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

ParamValue S(const char* s) { return ParamValue::ofString(s); }
ParamValue I(int64_t i) { return ParamValue::ofInt(i); }
ParamValue D(double d) { return ParamValue::ofDouble(d); }
ParamValue B(bool b) { return ParamValue::ofBool(b); }

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST(ParamReader, NamesEveryTypeAParameterCanHave) {
  using cemsac::common::paramTypeName;
  EXPECT_STREQ(paramTypeName(B(true)), "a boolean");
  EXPECT_STREQ(paramTypeName(I(1)), "an integer");
  EXPECT_STREQ(paramTypeName(D(1)), "a number");
  EXPECT_STREQ(paramTypeName(S("")), "a string");
  EXPECT_STREQ(paramTypeName(ParamValue::ofList({})), "a list");
  EXPECT_STREQ(paramTypeName(ParamValue::ofDictionary({})), "a dictionary");
  EXPECT_STREQ(paramTypeName(ParamValue{}), "an unsupported value");
}

TEST(ParamReader, UnsetParametersKeepTheDefaultAndAreRecorded) {
  ParamReader r = readerOf({});
  EXPECT_FALSE(r.integer("a", "doc"));
  EXPECT_FALSE(r.real("b", "doc"));
  EXPECT_FALSE(r.flag("c", "doc"));
  EXPECT_FALSE(r.text("d", "doc"));
  EXPECT_FALSE(r.intList("e", "doc"));
  EXPECT_FALSE(r.integer("a", "doc"));  // read twice, recorded once
  EXPECT_EQ(r.readKeys(), (std::vector<std::string>{"a", "b", "c", "d", "e"}));
}

TEST(ParamReader, IntegerTakesIntsIntegralRealsAndDecimalStrings) {
  ParamReader r = readerOf({{"int", I(-7)},
                            {"real", D(1e6)},
                            {"big", S("5000000000")},
                            {"half", D(2.5)},
                            {"word", S("abc")},
                            {"trailing", S("12abc")},
                            {"huge", D(1e300)},
                            {"flag", B(true)}});
  EXPECT_EQ(*r.integer("int", "doc"), -7);
  EXPECT_EQ(*r.integer("real", "doc"), 1000000);
  EXPECT_EQ(*r.integer("big", "doc"), 5000000000);
  EXPECT_EQ(messageOf([&] { r.integer("half", "some doc"); }),
            "parameter ~half is a number (2.5) but must be an integer (some doc)");
  EXPECT_EQ(messageOf([&] { r.integer("word", "doc"); }),
            "parameter ~word is a string ('abc') but must be an integer (doc)");
  EXPECT_EQ(messageOf([&] { r.integer("trailing", "doc"); }),
            "parameter ~trailing is a string ('12abc') but must be an integer (doc)");
  EXPECT_EQ(messageOf([&] { r.integer("huge", "doc"); }),
            "parameter ~huge is a number (1e+300) but must be an integer (doc)");
  EXPECT_EQ(messageOf([&] { r.integer("flag", "doc"); }),
            "parameter ~flag is a boolean (true) but must be an integer (doc)");
}

TEST(ParamReader, IntegerWithARange) {
  ParamReader r = readerOf({{"n", I(0)}, {"m", I(3)}});
  EXPECT_EQ(messageOf([&] { r.integer("n", "doc", 1, 1024); }), "parameter ~n must be in [1, 1024], got 0");
  EXPECT_EQ(messageOf([&] { r.integer("n", "doc", 1, 1024, "one per slot"); }),
            "parameter ~n must be in [1, 1024], got 0 (one per slot)");
  EXPECT_EQ(*r.integer("m", "doc", 1, 3), 3);
}

TEST(ParamReader, RealTakesIntsRealsAndNumericStrings) {
  ParamReader r = readerOf({{"int", I(3)},
                            {"real", D(0.25)},
                            {"inf", S("inf")},
                            {"ninf", S("-inf")},
                            {"small", S("1e-05")},
                            {"word", S("fast")},
                            {"empty", S("")},
                            {"flag", B(false)},
                            {"list", ParamValue::ofList({I(1), S("x")})}});
  EXPECT_EQ(*r.real("int", "doc"), 3.0);
  EXPECT_EQ(*r.real("real", "doc"), 0.25);
  EXPECT_EQ(*r.real("inf", "doc"), kInf);
  EXPECT_EQ(*r.real("ninf", "doc"), -kInf);
  EXPECT_EQ(*r.real("small", "doc"), 1e-05);
  EXPECT_EQ(messageOf([&] { r.real("word", "Hz"); }), "parameter ~word is a string ('fast') but must be a number (Hz)");
  EXPECT_EQ(messageOf([&] { r.real("empty", "Hz"); }), "parameter ~empty is a string ('') but must be a number (Hz)");
  EXPECT_EQ(messageOf([&] { r.real("flag", "Hz"); }), "parameter ~flag is a boolean (false) but must be a number (Hz)");
  EXPECT_EQ(messageOf([&] { r.real("list", "Hz"); }), "parameter ~list is a list ([1, 'x']) but must be a number (Hz)");
}

TEST(ParamReader, FlagTakesOnlyABoolean) {
  ParamReader r = readerOf({{"yes", B(true)}, {"quoted", S("true")}, {"one", I(1)}, {"maybe", S("maybe")}});
  EXPECT_TRUE(*r.flag("yes", "doc"));
  EXPECT_EQ(messageOf([&] { r.flag("quoted", "doc"); }),
            "parameter ~quoted is a string ('true') but must be true or false (doc)");
  EXPECT_EQ(messageOf([&] { r.flag("one", "doc"); }),
            "parameter ~one is an integer (1) but must be true or false (doc)");
  EXPECT_EQ(messageOf([&] { r.flag("maybe", "doc"); }),
            "parameter ~maybe is a string ('maybe') but must be true or false (doc)");
}

TEST(ParamReader, TextTakesOnlyAString) {
  ParamReader r = readerOf({{"s", S("a.bag")}, {"n", I(5)}, {"d", ParamValue::ofDictionary({{"x", I(1)}})}});
  EXPECT_EQ(*r.text("s", "doc"), "a.bag");
  EXPECT_EQ(messageOf([&] { r.text("n", "the run bag"); }),
            "parameter ~n is an integer (5) but must be a string (the run bag)");
  EXPECT_EQ(messageOf([&] { r.text("d", "doc"); }), "parameter ~d is a dictionary ({x: 1}) but must be a string (doc)");
}

TEST(ParamReader, IntListNamesTheBadElement) {
  ParamReader r = readerOf({{"ok", ParamValue::ofList({I(256), D(64.0), S("32")})},
                            {"bad", ParamValue::ofList({I(256), S("wide")})},
                            {"scalar", I(256)}});
  EXPECT_EQ(*r.intList("ok", "doc"), (std::vector<int64_t>{256, 64, 32}));
  EXPECT_EQ(messageOf([&] { r.intList("bad", "sizes"); }),
            "parameter ~bad[1] is a string ('wide') but must be an integer (sizes)");
  EXPECT_EQ(messageOf([&] { r.intList("scalar", "sizes"); }),
            "parameter ~scalar is an integer (256) but must be a list of integers (sizes)");
}

TEST(ParamReader, ALongValueIsCut) {
  const std::string path(100, 'x');
  ParamReader r = readerOf({{"p", S(path.c_str())}});
  const std::string m = messageOf([&] { r.integer("p", "doc"); });
  EXPECT_NE(m.find("('" + std::string(56, 'x') + "...)"), std::string::npos) << m;
  EXPECT_LT(m.size(), 120u) << m;
}

TEST(ParamReader, RangesHaveOneWording) {
  using cemsac::common::checkAbove;
  using cemsac::common::checkAtLeast;
  using cemsac::common::checkInRange;
  EXPECT_EQ(checkInRange("k", 5, 1, 10), 5);
  EXPECT_EQ(messageOf([] { checkInRange("k", 11, 1, 10); }), "parameter ~k must be in [1, 10], got 11");
  EXPECT_EQ(messageOf([] { checkInRange("k", kNaN, 0.0, 1.0); }), "parameter ~k must be in [0, 1], got nan");
  EXPECT_EQ(messageOf([] { checkAtLeast<int64_t>("seed", -1, 0); }), "parameter ~seed must be >= 0, got -1");
  EXPECT_EQ(messageOf([] { checkAtLeast("rate", -5.0, 0.0, "0 = real time"); }),
            "parameter ~rate must be a finite number >= 0, got -5 (0 = real time)");
  EXPECT_EQ(messageOf([] { checkAtLeast("rate", kInf, 0.0); }),
            "parameter ~rate must be a finite number >= 0, got inf");
  EXPECT_EQ(checkAtLeast("rate", 0.0, 0.0), 0.0);
  EXPECT_EQ(messageOf([] { checkAbove("period", 0.0, 0.0, "seconds"); }),
            "parameter ~period must be a finite number > 0, got 0 (seconds)");
  EXPECT_EQ(checkAbove("period", 0.5, 0.0), 0.5);
}

TEST(ParamReader, UnknownKeysAreRefusedListingWhatTheNodeReads) {
  ParamReader r = readerOf({{"num_envs", I(2)}, {"num_env", I(4)}});
  r.integer("env", "doc");
  r.integer("num_envs", "doc");
  EXPECT_EQ(messageOf([&] { r.rejectUnknown(); }),
            "unknown parameter ~num_env (did you mean ~num_envs?): test_node reads ~env, ~num_envs "
            "(see test_node --help)");
  r.alsoReads({"num_env"});  // read elsewhere: no longer unknown
  EXPECT_EQ(messageOf([&] { r.rejectUnknown(); }), "");
}

TEST(ParamReader, AnUnknownKeyFarFromEveryKnownOneHasNoGuess) {
  ParamReader r = readerOf({{"colour", S("red")}, {"bag/x", I(1)}});
  r.text("bag", "doc");
  r.text("checkpoint", "doc");
  EXPECT_EQ(messageOf([&] { r.rejectUnknown(); }),
            "unknown parameter ~colour: test_node reads ~bag, ~checkpoint (see test_node --help)");
}

TEST(ParamReader, NestedKeysBelongToTheirTopKey) {
  ParamReader r = readerOf({{"hidden/a", I(1)}, {"hiden/b", I(1)}});
  r.intList("hidden", "doc");
  EXPECT_EQ(messageOf([&] { r.rejectUnknown(); }).rfind("unknown parameter ~hiden/b (did you mean ~hidden?)", 0), 0u);
}
