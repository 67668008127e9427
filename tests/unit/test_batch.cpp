// Batch ranges of `strata run` and Python's sweep (modules/data/batch.h): --frames and --sweep
// parsing, sweeps given as JSON values, their product and the file-name suffixes, with the usage
// errors' text.

#include "data/batch.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace strata {
namespace {

std::string usageError(const std::function<void()>& f) {
    try {
        f();
    } catch (const UsageError& e) {
        return e.what();
    }
    return "(no usage error)";
}

TEST(FrameRange, HalfOpenWithStep) {
    const FrameRange all = parseFrameRange("0:36", 36);
    EXPECT_EQ(all.first, 0);
    EXPECT_EQ(all.last, 36);
    EXPECT_EQ(all.step, 1);
    const FrameRange some = parseFrameRange("3:20:4", 36);
    EXPECT_EQ(some.first, 3);
    EXPECT_EQ(some.last, 20);
    EXPECT_EQ(some.step, 4);
}

struct BadRange {
    const char* text;
    const char* message;
};

TEST(FrameRange, BadRangesAreUsageErrors) {
    const BadRange cases[] = {
        {"5", "--frames '5': expected FIRST:LAST or FIRST:LAST:STEP"},
        {"-1:4", "--frames '-1:4': expected FIRST:LAST"},
        {"1:a", "--frames '1:a': expected FIRST:LAST"},
        {"1:4:0", "--frames '1:4:0': the step must be at least 1"},
        {"4:4", "--frames '4:4': the range is empty"},
        {"6:2", "--frames '6:2': the range is empty"},
        {"0:37", "--frames '0:37': the animation has 36 frames (0 to 35), LAST may be at most 36"},
    };
    for (const BadRange& c : cases) {
        const std::string message = usageError([&] { parseFrameRange(c.text, 36); });
        EXPECT_EQ(message.rfind(c.message, 0), 0u) << c.text << ": " << message;
    }
}

TEST(Sweep, ValuesSplitOutsideBracketsAndQuotes) {
    const SweepAxis axis = parseSweep(R"(look.color=[1,0,0],[0,0.5,1],"a,b",plain)");
    EXPECT_EQ(axis.path, "look.color");
    ASSERT_EQ(axis.values.size(), 4u);
    EXPECT_EQ(axis.values[0], Json::array({1, 0, 0}));
    EXPECT_EQ(axis.values[1], Json::array({0, 0.5, 1}));
    EXPECT_EQ(axis.values[2], Json("a,b"));
    EXPECT_EQ(axis.values[3], Json("plain"));
    EXPECT_EQ(axis.labels[0], "1_0_0");
    EXPECT_EQ(axis.labels[1], "0_0.5_1");
    EXPECT_EQ(axis.labels[2], "a_b");
}

TEST(Sweep, BadSweepsAreUsageErrors) {
    const BadRange cases[] = {
        {"look.opacity", "--sweep 'look.opacity': expected ID.PROPERTY=VALUE1,VALUE2,..."},
        {"opacity=1,2", "--sweep opacity: expected ID.PROPERTY before '='"},
        {"look.opacity=1,,2", "--sweep look.opacity: an empty value"},
        {"look.opacity=1,", "--sweep look.opacity: an empty value"},
        {"look.opacity=0.5,0.5", "--sweep look.opacity: the value '0.5' is given twice"},
        {"look.color=[1,0", "--sweep look.color: an unclosed bracket or quote"},
        {"look.color=1]", "--sweep look.color: ']' without its opening bracket"},
    };
    for (const BadRange& c : cases) {
        const std::string message = usageError([&] { parseSweep(c.text); });
        EXPECT_EQ(message.rfind(c.message, 0), 0u) << c.text << ": " << message;
    }
}

TEST(BatchItems, ProductWithTheFrameFastest) {
    const std::vector<SweepAxis> axes = {parseSweep("a.x=1,2"), parseSweep("b.y=red,blue,green")};
    const std::vector<BatchItem> items = batchItems({4, 6}, axes);
    ASSERT_EQ(items.size(), 12u);
    EXPECT_EQ(items[0].frame, 4);
    EXPECT_EQ(items[1].frame, 6);
    EXPECT_EQ(items[0].suffix, "_a.x=1_b.y=red");
    EXPECT_EQ(items[2].suffix, "_a.x=1_b.y=blue");
    EXPECT_EQ(items[6].suffix, "_a.x=2_b.y=red");
    EXPECT_EQ(items[11].suffix, "_a.x=2_b.y=green");
    EXPECT_EQ(items[11].values, (std::vector<std::size_t>{1, 2}));
    // Without an animation: one item per combination, no frame; without a sweep, no suffix.
    EXPECT_EQ(batchItems({}, axes).size(), 6u);
    EXPECT_EQ(batchItems({}, axes)[0].frame, -1);
    EXPECT_EQ(batchItems({0, 1, 2}, {})[2].suffix, "");
}

TEST(BatchItems, ValuesThatWouldShareAFileNameAreRefused) {
    const std::vector<SweepAxis> axes = {parseSweep(R"(a.s="x y","x,y")")};
    EXPECT_EQ(usageError([&] { batchItems({}, axes); }),
              "--sweep: a.s=\"x y\" and a.s=\"x,y\" would write the same file names (*_a.s=x_y): "
              "file names keep only letters, digits and ._+-");
}

TEST(Sweep, JsonValuesNameTheirFilesAsTheCommandLineDoes) {
    // Python's net.sweep("look.color", [[1, 0, 0], "plain", 0.5]): a string is its own text.
    const SweepAxis axis =
        sweepAxis("look.color", {Json::array({1, 0, 0}), Json("plain"), Json(0.5)}, "sweep");
    EXPECT_EQ(axis.texts, (std::vector<std::string>{"[1,0,0]", "plain", "0.5"}));
    EXPECT_EQ(axis.labels, (std::vector<std::string>{"1_0_0", "plain", "0.5"}));
    EXPECT_EQ(batchItems({}, {axis}, "sweep")[0].suffix, "_look.color=1_0_0");
    EXPECT_EQ(axis.labels, parseSweep("look.color=[1,0,0],plain,0.5").labels);
    EXPECT_EQ(usageError([] {
                  sweepAxis("look.opacity", {Json(0.5), Json(0.5)}, "sweep");
              }),
              "sweep look.opacity: the value '0.5' is given twice");
    EXPECT_EQ(usageError([] { sweepAxis("look.opacity", {}, "sweep"); }),
              "sweep look.opacity: no values to sweep");
    EXPECT_EQ(usageError([] {
                  batchItems({}, {sweepAxis("a.s", {Json("x y"), Json("x,y")}, "sweep")}, "sweep");
              }),
              "sweep: a.s=x y and a.s=x,y would write the same file names (*_a.s=x_y): file names "
              "keep only letters, digits and ._+-");
}

}  // namespace
}  // namespace strata
