// Parameter specs and values (graph/param.h), and parsing one value as the text format and the
// command line write it (parseParamValue in graph/format.h).
#include "core/error.h"
#include "graph/format.h"
#include "graph/param.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace kage;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

Value num(double a, double b = 0, double c = 0) { return Value{{a, b, c}, {}, false}; }
Value str(const std::string& s) { return Value{{0, 0, 0}, s, false}; }
Value automatic()
{
    Value v;
    v.automatic = true;
    return v;
}

bool accepts(const ParamSpec& spec, const Value& v)
{
    std::string why;
    const bool ok = spec.accepts(v, why);
    EXPECT_EQ(ok, why.empty()) << "why: '" << why << "'";
    return ok;
}

std::string why(const ParamSpec& spec, const Value& v)
{
    std::string w;
    EXPECT_FALSE(spec.accepts(v, w));
    return w;
}

std::string parseError(const std::string& text, const ParamSpec& spec)
{
    try {
        parseParamValue(text, spec, "here");
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw something other than kage::Error: " << e.what();
        return "";
    }
    ADD_FAILURE() << "no error for '" << text << "'";
    return "";
}

} // namespace

// ---- ParamValue -------------------------------------------------------------------------------

TEST(ParamValue, ConstantHoldsAtEveryFrame)
{
    const ParamValue v(num(3, 4));
    EXPECT_FALSE(v.animated());
    EXPECT_EQ(v.at(-100), num(3, 4));
    EXPECT_EQ(v.at(7.5), num(3, 4));
    const ParamValue s(str("over"));
    EXPECT_EQ(s.at(1).s, "over");
    const ParamValue a(automatic());
    EXPECT_TRUE(a.at(1).automatic);
}

TEST(ParamValue, KeyedVec2EvaluatesPerComponent)
{
    ParamValue v;
    v.setKey({0, {0, 100, 0}, Interp::Linear});
    v.setKey({10, {10, 80, 0}, Interp::Constant});
    v.setKey({20, {-10, 0, 0}, Interp::Linear});
    ASSERT_TRUE(v.animated());
    EXPECT_EQ(v.at(0).v, (std::array<double, 3>{0, 100, 0}));
    const Value mid = v.at(5);
    EXPECT_DOUBLE_EQ(mid.v[0], 5);
    EXPECT_DOUBLE_EQ(mid.v[1], 90);
    EXPECT_DOUBLE_EQ(mid.v[2], 0);
    EXPECT_DOUBLE_EQ(v.at(2.5).v[0], 2.5);
    EXPECT_DOUBLE_EQ(v.at(2.5).v[1], 95);
    // The key at 10 is constant: its value holds until the next key.
    EXPECT_EQ(v.at(15).v, (std::array<double, 3>{10, 80, 0}));
    EXPECT_EQ(v.at(19.99).v, (std::array<double, 3>{10, 80, 0}));
    EXPECT_EQ(v.at(20).v, (std::array<double, 3>{-10, 0, 0}));
    // Before the first key and after the last, the end values hold.
    EXPECT_EQ(v.at(-5).v, (std::array<double, 3>{0, 100, 0}));
    EXPECT_EQ(v.at(100).v, (std::array<double, 3>{-10, 0, 0}));
    EXPECT_FALSE(v.at(5).automatic);
}

TEST(ParamValue, SetKeyKeepsKeysSortedAndReplacesTheKeyAtTheSameFrame)
{
    ParamValue v;
    v.setKey({10, {1, 0, 0}, Interp::Linear});
    v.setKey({1, {0, 0, 0}, Interp::Linear});
    v.setKey({5, {7, 0, 0}, Interp::Smooth});
    ASSERT_EQ(v.keys().size(), 3u);
    EXPECT_EQ(v.keys()[0].frame, 1);
    EXPECT_EQ(v.keys()[1].frame, 5);
    EXPECT_EQ(v.keys()[2].frame, 10);

    v.setKey({5, {2, 3, 0}, Interp::Constant});
    ASSERT_EQ(v.keys().size(), 3u);
    EXPECT_EQ(v.keys()[1], (AnimKey{5, {2, 3, 0}, Interp::Constant}));
    EXPECT_EQ(v.at(5).v[0], 2);
    v.setKey({10, {9, 0, 0}, Interp::Linear});
    ASSERT_EQ(v.keys().size(), 3u);
    EXPECT_EQ(v.at(10).x(), 9);

    EXPECT_TRUE(v.removeKey(5));
    EXPECT_FALSE(v.removeKey(5));
    EXPECT_EQ(v.keys().size(), 2u);
    EXPECT_DOUBLE_EQ(v.at(5.5).x(), 4.5);  // linear from (1, 0) to (10, 9)

    v.setConstant(num(42));
    EXPECT_FALSE(v.animated());
    EXPECT_EQ(v.at(5).x(), 42);
}

TEST(ParamValue, Equality)
{
    ParamValue a, b;
    a.setKey({1, {1, 0, 0}, Interp::Linear});
    b.setKey({1, {1, 0, 0}, Interp::Linear});
    EXPECT_EQ(a, b);
    b.setKey({1, {1, 0, 0}, Interp::Smooth});
    EXPECT_NE(a, b);
    EXPECT_NE(ParamValue(num(1)), ParamValue(num(2)));
}

// ---- ParamSpec::accepts -----------------------------------------------------------------------

TEST(ParamSpec, AcceptsRanges)
{
    const ParamSpec sigma = floatParam("sigma", 0, 0, 1000, "");
    EXPECT_TRUE(accepts(sigma, num(0)));
    EXPECT_TRUE(accepts(sigma, num(1000)));  // inclusive
    EXPECT_TRUE(accepts(sigma, num(2.5)));
    EXPECT_THAT(why(sigma, num(-1)), HasSubstr("out of range [0, 1000]"));
    EXPECT_THAT(why(sigma, num(1000.5)), HasSubstr("out of range"));
    EXPECT_THAT(why(floatParam("d", 1, 1, std::nullopt, ""), num(0)), HasSubstr("at least 1"));
    EXPECT_THAT(why(floatParam("d", 0, std::nullopt, 5, ""), num(6)), HasSubstr("at most 5"));
    EXPECT_TRUE(accepts(floatParam("free", 0, std::nullopt, std::nullopt, ""), num(-1e300)));

    const ParamSpec count = intParam("n", 1, 0, 16, "");
    EXPECT_TRUE(accepts(count, num(16)));
    EXPECT_THAT(why(count, num(1.5)), HasSubstr("whole number"));
    EXPECT_THAT(why(count, num(17)), HasSubstr("out of range"));

    // Every component of a vector is checked.
    ParamSpec v = vec3Param("p", {0, 0, 0}, "");
    v.min = -1;
    v.max = 1;
    EXPECT_TRUE(accepts(v, num(1, -1, 0)));
    EXPECT_FALSE(accepts(v, num(0, 0, 2)));
    EXPECT_FALSE(accepts(v, num(0, -2, 0)));
}

TEST(ParamSpec, AcceptsEnumChoices)
{
    const ParamSpec op = enumParam("operation", {"over", "under", "plus"}, "over", "");
    EXPECT_TRUE(accepts(op, str("over")));
    EXPECT_TRUE(accepts(op, str("plus")));
    EXPECT_EQ(why(op, str("Over")), "\"Over\" is not one of over under plus");
    EXPECT_FALSE(accepts(op, str("")));
}

TEST(ParamSpec, AcceptsAutoOnlyWhenAllowed)
{
    const ParamSpec plain = floatParam("x", 0, 0, 10, "");
    EXPECT_THAT(why(plain, automatic()), HasSubstr("\"auto\""));
    const ParamSpec a = autoDefault(floatParam("x", 0, 1, 10, ""));
    EXPECT_TRUE(a.allowAuto);
    EXPECT_TRUE(a.defaultValue.automatic);
    EXPECT_TRUE(accepts(a, automatic()));
    // "auto" is not a number to range-check, but a number still is.
    EXPECT_FALSE(accepts(a, num(0)));
    EXPECT_TRUE(accepts(a, num(5)));
}

TEST(ParamSpec, AcceptsInfinityOnlyWhenAllowed)
{
    ParamSpec d = floatParam("distance", 1, 0, std::nullopt, "");
    EXPECT_THAT(why(d, num(INFINITY)), HasSubstr("finite"));
    EXPECT_THAT(why(d, num(NAN)), HasSubstr("finite"));
    d.allowInfinity = true;
    EXPECT_TRUE(accepts(d, num(INFINITY)));
    EXPECT_FALSE(accepts(d, num(-INFINITY)));  // below the minimum
    EXPECT_THAT(why(d, num(NAN)), HasSubstr("finite"));  // NaN never
}

TEST(ParamSpec, Helpers)
{
    EXPECT_EQ(componentCount(ParamType::Vec2), 2);
    EXPECT_EQ(componentCount(ParamType::Color), 3);
    EXPECT_EQ(componentCount(ParamType::Path), 0);
    EXPECT_TRUE(isNumeric(ParamType::Int));
    EXPECT_FALSE(isNumeric(ParamType::Bool));
    EXPECT_FALSE(isNumeric(ParamType::Enum));
    EXPECT_STREQ(paramTypeName(ParamType::Vec3), "vec3");
    const ParamSpec c = colorParam("c", {0.1, 0.2, 0.3}, "doc");
    EXPECT_EQ(c.type, ParamType::Color);
    EXPECT_EQ(c.defaultValue.v, (std::array<double, 3>{0.1, 0.2, 0.3}));
    EXPECT_EQ(c.doc, "doc");
    EXPECT_EQ(stringParam("f", "x", "", ParamType::Path).type, ParamType::Path);
    EXPECT_EQ(boolParam("b", true, "").defaultValue.x(), 1);
}

// ---- parseParamValue --------------------------------------------------------------------------

TEST(ParseParamValue, BareWords)
{
    const ParamSpec op = enumParam("operation", {"over", "under", "auto"}, "over", "");
    EXPECT_EQ(parseParamValue("under", op, "here").constant().s, "under");
    EXPECT_EQ(parseParamValue("\"under\"", op, "here").constant().s, "under");
    // An enum with a choice named "auto" takes it as that choice.
    const ParamValue a = parseParamValue("auto", op, "here");
    EXPECT_EQ(a.constant().s, "auto");
    EXPECT_FALSE(a.constant().automatic);

    const ParamSpec ground = autoDefault(floatParam("ground_row", 0, std::nullopt, std::nullopt, ""));
    EXPECT_TRUE(parseParamValue("auto", ground, "here").constant().automatic);
    EXPECT_TRUE(parseParamValue("\"auto\"", ground, "here").constant().automatic);
    EXPECT_DOUBLE_EQ(parseParamValue("412.5", ground, "here").constant().x(), 412.5);

    const ParamSpec file = stringParam("file", "", "", ParamType::Path);
    EXPECT_EQ(parseParamValue("frames/walk.####.png", file, "here").constant().s, "frames/walk.####.png");
    EXPECT_EQ(parseParamValue("/abs/path with spaces/a.exr", file, "here").constant().s, "/abs/path with spaces/a.exr");
    EXPECT_EQ(parseParamValue("C:\\shots\\a.exr", file, "here").constant().s, "C:\\shots\\a.exr");
    // Words that happen to be JSON are still the text typed for a string or path.
    EXPECT_EQ(parseParamValue("2024", file, "here").constant().s, "2024");
    EXPECT_EQ(parseParamValue("true", file, "here").constant().s, "true");
    EXPECT_EQ(parseParamValue("null", file, "here").constant().s, "null");
    EXPECT_EQ(parseParamValue("[1, 2]", stringParam("s", "", ""), "here").constant().s, "[1, 2]");
    EXPECT_EQ(parseParamValue("\"quoted\"", file, "here").constant().s, "quoted");
    EXPECT_EQ(parseParamValue("", file, "here").constant().s, "");
}

TEST(ParseParamValue, Json)
{
    const ParamSpec shift = vec2Param("shift", {0, 0}, "");
    EXPECT_EQ(parseParamValue("[3, -4.5]", shift, "here").constant().v, (std::array<double, 3>{3, -4.5, 0}));
    const ParamSpec color = colorParam("color", {1, 1, 1}, "");
    EXPECT_EQ(parseParamValue("[0.25, 0.5, 1]", color, "here").constant().v, (std::array<double, 3>{0.25, 0.5, 1}));
    EXPECT_DOUBLE_EQ(parseParamValue("2.5", floatParam("s", 0, 0, 10, ""), "here").constant().x(), 2.5);
    EXPECT_EQ(parseParamValue("7", intParam("n", 0, 0, 10, ""), "here").constant().x(), 7);
    EXPECT_EQ(parseParamValue("true", boolParam("b", false, ""), "here").constant().x(), 1);
    EXPECT_EQ(parseParamValue("false", boolParam("b", true, ""), "here").constant().x(), 0);

    const ParamValue keyed = parseParamValue(R"({"keys": [[1, [0, 0]], [11, [10, -10], "smooth"]]})", shift, "here");
    ASSERT_TRUE(keyed.animated());
    ASSERT_EQ(keyed.keys().size(), 2u);
    EXPECT_EQ(keyed.keys()[0], (AnimKey{1, {0, 0, 0}, Interp::Linear}));
    EXPECT_EQ(keyed.keys()[1], (AnimKey{11, {10, -10, 0}, Interp::Smooth}));
    EXPECT_DOUBLE_EQ(keyed.at(6).v[0], 5);
    EXPECT_DOUBLE_EQ(keyed.at(6).v[1], -5);

    ParamSpec far = floatParam("distance", 1, 0, std::nullopt, "");
    far.allowInfinity = true;
    EXPECT_TRUE(std::isinf(parseParamValue("inf", far, "here").constant().x()));
    EXPECT_TRUE(std::isinf(parseParamValue("\"inf\"", far, "here").constant().x()));
}

TEST(ParseParamValue, ErrorsArePrefixedAndSayWhatIsWrong)
{
    const ParamSpec op = enumParam("operation", {"over", "under"}, "over", "");
    EXPECT_THAT(parseError("sideways", op), StartsWith("here: "));
    EXPECT_THAT(parseError("sideways", op), HasSubstr("\"sideways\" is not one of over under"));
    const ParamSpec sigma = floatParam("sigma", 0, 0, 1000, "");
    EXPECT_THAT(parseError("-1", sigma), HasSubstr("out of range"));
    EXPECT_THAT(parseError("auto", sigma), HasSubstr("expects a float"));
    EXPECT_THAT(parseError("NaN", sigma), HasSubstr("expects a float"));
    EXPECT_THAT(parseError("inf", sigma), HasSubstr("expects a float"));
    EXPECT_THAT(parseError("[1]", sigma), HasSubstr("expects a float"));
    EXPECT_THAT(parseError("1e999", sigma), StartsWith("here: "));
    EXPECT_THAT(parseError("[1, 2, 3]", vec2Param("shift", {0, 0}, "")), HasSubstr("vec2"));
    EXPECT_THAT(parseError("[1, \"a\"]", vec2Param("shift", {0, 0}, "")), HasSubstr("2 numbers"));
    EXPECT_THAT(parseError("1", boolParam("b", false, "")), HasSubstr("expects a bool"));
    EXPECT_THAT(parseError("2.5", intParam("n", 0, 0, 10, "")), HasSubstr("whole number"));
    EXPECT_THAT(parseError(R"({"keys": [[5, 1], [1, 2]]})", sigma), HasSubstr("increasing frame order"));
    // Whatever is typed for an enum is the word itself, keys too.
    EXPECT_THAT(parseError(R"({"keys": [[1, "over"]]})", op), HasSubstr("is not one of over under"));
    EXPECT_THAT(parseError(R"({"keys": [[1, true]]})", boolParam("b", false, "")), HasSubstr("cannot be keyed"));
    EXPECT_THAT(parseError(R"({"keys": [[1, "auto"]]})", autoDefault(floatParam("g", 0, std::nullopt, std::nullopt, ""))),
                HasSubstr("auto"));
}
