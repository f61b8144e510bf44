// Frame lists and frame-numbered paths (graph/frames.h).
#include "core/error.h"
#include "graph/frames.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

using namespace kage;
using ::testing::HasSubstr;

namespace {

std::vector<int> range(int first, int last, int step = 1)
{
    std::vector<int> out;
    if (first <= last)
        for (int f = first; f <= last; f += step) out.push_back(f);
    else
        for (int f = first; f >= last; f -= step) out.push_back(f);
    return out;
}

std::string framesError(const std::string& text)
{
    try {
        parseFrames(text);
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

TEST(ParseFrames, Range)
{
    EXPECT_EQ(parseFrames("1-10"), range(1, 10));
    EXPECT_EQ(parseFrames("1-10").size(), 10u);
    EXPECT_EQ(parseFrames("5"), std::vector<int>{5});
    EXPECT_EQ(parseFrames("7-7"), std::vector<int>{7});
    EXPECT_EQ(parseFrames("0"), std::vector<int>{0});
}

TEST(ParseFrames, Step)
{
    const std::vector<int> f = parseFrames("1-100x2");
    EXPECT_EQ(f, range(1, 99, 2));
    EXPECT_EQ(f.size(), 50u);
    EXPECT_EQ(f.front(), 1);
    EXPECT_EQ(f.back(), 99);  // the step need not land on the last frame
    EXPECT_EQ(parseFrames("1-10x3"), (std::vector<int>{1, 4, 7, 10}));
    EXPECT_EQ(parseFrames("1-10x100"), std::vector<int>{1});
}

TEST(ParseFrames, List)
{
    std::vector<int> expected = range(1, 47, 2);
    expected.push_back(60);
    EXPECT_EQ(parseFrames("1-48x2,60"), expected);
    EXPECT_EQ(parseFrames("1-48x2,60").size(), 25u);
    // In the order written, repeats kept.
    EXPECT_EQ(parseFrames("3,1,2,1"), (std::vector<int>{3, 1, 2, 1}));
    EXPECT_EQ(parseFrames("1-3,10-12"), (std::vector<int>{1, 2, 3, 10, 11, 12}));
}

TEST(ParseFrames, CountsDown)
{
    EXPECT_EQ(parseFrames("10-1"), (std::vector<int>{10, 9, 8, 7, 6, 5, 4, 3, 2, 1}));
    EXPECT_EQ(parseFrames("10-1x3"), (std::vector<int>{10, 7, 4, 1}));
}

TEST(ParseFrames, NegativeFrames)
{
    EXPECT_EQ(parseFrames("-5--1"), (std::vector<int>{-5, -4, -3, -2, -1}));
    EXPECT_EQ(parseFrames("-3"), std::vector<int>{-3});
    EXPECT_EQ(parseFrames("-2-2"), (std::vector<int>{-2, -1, 0, 1, 2}));
    EXPECT_EQ(parseFrames("2--2x2"), (std::vector<int>{2, 0, -2}));
    EXPECT_EQ(parseFrames("-1--3"), (std::vector<int>{-1, -2, -3}));
}

TEST(ParseFrames, Errors)
{
    const std::string zero = framesError("10-1x0");
    EXPECT_THAT(zero, HasSubstr("'10-1x0'"));
    EXPECT_THAT(zero, HasSubstr("step"));
    EXPECT_THAT(framesError("a-b"), HasSubstr("'a-b'"));
    EXPECT_THAT(framesError(""), HasSubstr("empty"));
    const std::string gap = framesError("1,,2");
    EXPECT_THAT(gap, HasSubstr("'1,,2'"));
    EXPECT_THAT(gap, HasSubstr("empty"));
    // The wrong part is quoted within the list.
    EXPECT_THAT(framesError("1-10,5-x,20"), HasSubstr("'5-x'"));
    for (const char* bad : {"1-10x-2", "1-10x", "1-", "x", "1,", ",1", "1.5", "1-10x1.5", " 1", "1 - 10", "--1",
                            "99999999999", "1-99999999999", "1-2000000000"})
        EXPECT_FALSE(framesError(bad).empty()) << bad;
}

TEST(ExpandFramePattern, Hashes)
{
    EXPECT_EQ(expandFramePattern("walk.####.png", 7), "walk.0007.png");
    EXPECT_EQ(expandFramePattern("walk.####.png", 12345), "walk.12345.png");
    EXPECT_EQ(expandFramePattern("walk.#.png", 7), "walk.7.png");
    EXPECT_EQ(expandFramePattern("frames/walk_####.exr", 0), "frames/walk_0000.exr");
    EXPECT_TRUE(hasFramePattern("walk.####.png"));
}

TEST(ExpandFramePattern, AtSigns)
{
    EXPECT_EQ(expandFramePattern("walk.@@@.png", 7), "walk.007.png");
    EXPECT_EQ(expandFramePattern("walk.@@@@.png", 42), "walk.0042.png");
    EXPECT_TRUE(hasFramePattern("walk.@@@.png"));
}

TEST(ExpandFramePattern, Printf)
{
    EXPECT_EQ(expandFramePattern("walk.%04d.png", 7), "walk.0007.png");
    EXPECT_EQ(expandFramePattern("walk.%d.png", 7), "walk.7.png");
    EXPECT_EQ(expandFramePattern("walk.%d.png", 1234), "walk.1234.png");
    EXPECT_EQ(expandFramePattern("walk.%02d.png", 123), "walk.123.png");
    EXPECT_TRUE(hasFramePattern("walk.%04d.png"));
    EXPECT_TRUE(hasFramePattern("walk.%d.png"));
}

TEST(ExpandFramePattern, NoPattern)
{
    EXPECT_EQ(expandFramePattern("still.png", 7), "still.png");
    EXPECT_EQ(expandFramePattern("", 7), "");
    EXPECT_EQ(expandFramePattern("/a/b/plate_v002.exr", 3), "/a/b/plate_v002.exr");
    EXPECT_FALSE(hasFramePattern("still.png"));
    EXPECT_FALSE(hasFramePattern("/a/b/plate_v002.exr"));
    EXPECT_FALSE(hasFramePattern("100%.png"));
}

TEST(ExpandFramePattern, EveryRunIsReplaced)
{
    EXPECT_EQ(expandFramePattern("shot_##/walk.####.png", 5), "shot_05/walk.0005.png");
}

// The cap counts every frame of the list: a range just under it followed by single frames
// (fuzz_frames found "-40,1000001-3,1,3,1000" giving 1,000,003 frames).
TEST(ParseFrames, SingleFramesCountTowardTheCap)
{
    EXPECT_EQ(parseFrames("1-999999,5").size(), 1000000u);
    try {
        parseFrames("-40,1000001-3,1,3,1000");
        FAIL() << "a list of 1,000,003 frames was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("more than a million frames"), std::string::npos) << e.what();
    }
}

// ---- One cap and one checked conversion for every frame number (graph/limits.h) -------------------

TEST(FrameLimits, FrameNumbersBeyondTheLimitAreRefusedWherever)
{
    EXPECT_EQ(checkedFrame(100000000, "frame"), 100000000);
    EXPECT_EQ(checkedFrame(-99999999.6, "frame"), -100000000);
    EXPECT_EQ(checkedFrame(12.4, "frame"), 12);
    try {
        checkedFrame(2147483648.0, "the output file's frame,");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "the output file's frame, 2147483648, is beyond the frames kage renders (frames run from -100000000 to 100000000)");
    }
    EXPECT_THROW(checkedFrame(NAN, "frame"), Error);
    EXPECT_THROW(checkedFrame(INFINITY, "frame"), Error);
    EXPECT_THROW(parseFrames("2147483000"), Error);
    EXPECT_THROW(parseFrames("100000001"), Error);
    EXPECT_THROW(parseFrames("-100000001--100000000"), Error);
    EXPECT_EQ(parseFrames("99999999-100000000"), (std::vector<int>{99999999, 100000000}));
}

TEST(FrameLimits, ASpanIsCappedAndNeverLoopsPastTheEndOfInt)
{
    EXPECT_EQ(frameSpan(2147483645, 2147483647, "range").size(), 3u);  // the loop counts in long long
    EXPECT_EQ(frameSpan(-3, 0, "range"), (std::vector<int>{-3, -2, -1, 0}));
    EXPECT_TRUE(frameSpan(5, 4, "range").empty());
    try {
        frameSpan(1, 2147483000, "the graph's frame range");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "the graph's frame range 1-2147483000 has more than a million frames");
    }
}

TEST(FrameLimits, FramesPrintAsDigits)
{
    EXPECT_EQ(frameText(1234567), "1234567");
    EXPECT_EQ(frameText(-100000000), "-100000000");
    EXPECT_EQ(frameText(12.25), "12.25");
    EXPECT_EQ(frameText(1234567.5), "1234567.5");
    EXPECT_EQ(frameText(0.1), "0.1");
    EXPECT_EQ(frameText(INFINITY), "inf");
}
