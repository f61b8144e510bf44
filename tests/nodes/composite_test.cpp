#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <memory>

using namespace kage;
using namespace kage::testing;

namespace {
const Image fg = filled(20, 10, Box2i{2, 2, 6, 6}, 0.4f, 0.2f, 0.0f, 0.5f);
const Image bg = filled(20, 10, Box2i{4, 0, 20, 10}, 0.1f, 0.3f, 0.5f, 1.0f);

std::array<float, 4> composite(const std::string& op, int x, int y)
{
    NodeHarness n("Composite");
    n.input("A", fg).input("B", bg).set("operation", op);
    const ImagePtr out = n.evaluate();
    return {out->at(x, y, 0), out->at(x, y, 1), out->at(x, y, 2), out->at(x, y, 3)};
}
} // namespace

TEST(Composite, OverIsAPlusBTimesOneMinusAlphaA)
{
    const auto p = composite("over", 5, 5);  // both present
    EXPECT_FLOAT_EQ(p[0], 0.4f + 0.1f * 0.5f);
    EXPECT_FLOAT_EQ(p[2], 0.0f + 0.5f * 0.5f);
    EXPECT_FLOAT_EQ(p[3], 1.0f);
    const auto a = composite("over", 2, 2);  // A only
    EXPECT_FLOAT_EQ(a[0], 0.4f);
    EXPECT_FLOAT_EQ(a[3], 0.5f);
}

TEST(Composite, UnderPlusScreenMultiply)
{
    auto p = composite("under", 5, 5);
    EXPECT_FLOAT_EQ(p[0], 0.1f);  // B is opaque: A does not show
    p = composite("plus", 5, 5);
    EXPECT_FLOAT_EQ(p[1], 0.5f);
    EXPECT_FLOAT_EQ(p[3], 1.5f);
    p = composite("screen", 5, 5);
    EXPECT_FLOAT_EQ(p[0], 0.4f + 0.1f - 0.04f);
    p = composite("multiply", 5, 5);
    // W3C multiply with source-over: A B + A (1 - b) + B (1 - a)
    EXPECT_FLOAT_EQ(p[0], 0.4f * 0.1f + 0.4f * 0.0f + 0.1f * 0.5f);
    EXPECT_FLOAT_EQ(p[3], 1.0f);
    // Where A is transparent, multiply keeps B.
    p = composite("multiply", 10, 5);
    EXPECT_FLOAT_EQ(p[0], 0.1f);
}

TEST(Composite, TheDataWindowIsTheUnion)
{
    NodeHarness n("Composite");
    n.input("A", fg).input("B", bg);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{2, 0, 20, 10}));
}

TEST(Composite, WithoutAItPassesBThrough)
{
    NodeHarness n("Composite");
    n.input("B", bg);
    EXPECT_EQ(n.hash(), n.inputHash("B"));
    EXPECT_EQ(compare(*n.evaluate(), bg).maxAbs, 0.0);
}

TEST(Composite, OverATransparentImageChangesNothing)
{
    NodeHarness n("Composite");
    n.input("A", Image(Box2i{0, 0, 20, 10}, Box2i{})).input("B", bg);
    EXPECT_EQ(compare(*n.evaluate(), bg).maxAbs, 0.0);
}

// Every operation, at every pixel, for windows that overlap, nest, touch and miss each other: the
// output rows are cut into copied, zeroed and mixed spans, so each kind of edge is checked
// against the formulas evaluated pixel by pixel.
TEST(Composite, EveryPixelMatchesTheFormulasWhateverTheWindows)
{
    const auto reference = [](const std::string& op, const float* A, const float* B, int c) {
        const float aa = A[3], ba = B[3];
        if (op == "over") return A[c] + B[c] * (1 - aa);
        if (op == "under") return B[c] + A[c] * (1 - ba);
        if (op == "plus") return A[c] + B[c];
        if (op == "screen") return A[c] + B[c] - A[c] * B[c];
        return c < 3 ? A[c] * B[c] + A[c] * (1 - ba) + B[c] * (1 - aa) : aa + ba - aa * ba;
    };
    const std::vector<std::pair<Box2i, Box2i>> windows = {
        {{2, 2, 6, 6}, {4, 0, 20, 10}},    // overlapping
        {{5, 3, 9, 7}, {0, 0, 20, 10}},    // A inside B
        {{0, 0, 20, 10}, {5, 3, 9, 7}},    // B inside A
        {{0, 0, 5, 4}, {5, 4, 12, 10}},    // touching corners
        {{0, 0, 3, 10}, {12, 0, 20, 10}},  // side by side, a gap between
        {{3, 1, 15, 3}, {1, 6, 18, 9}},    // one above the other
        {{4, 4, 4, 4}, {2, 2, 8, 8}},      // A empty
    };
    for (const auto& [wa, wb] : windows)
        for (const std::string op : {"over", "under", "plus", "screen", "multiply"}) {
            const Image a = filled(20, 10, wa, 0.4f, 0.2f, 0.1f, 0.5f);
            const Image b = filled(20, 10, wb, 0.1f, 0.3f, 0.5f, 0.75f);
            NodeHarness n("Composite");
            n.input("A", a).input("B", b).set("operation", op);
            const ImagePtr out = n.evaluate();
            for (int y = 0; y < 10; ++y)
                for (int x = 0; x < 20; ++x) {
                    const float A[4] = {a.at(x, y, 0), a.at(x, y, 1), a.at(x, y, 2), a.at(x, y, 3)};
                    const float B[4] = {b.at(x, y, 0), b.at(x, y, 1), b.at(x, y, 2), b.at(x, y, 3)};
                    for (int c = 0; c < 4; ++c)
                        ASSERT_FLOAT_EQ(out->at(x, y, c), reference(op, A, B, c)) << op << " at " << x << "," << y << " channel " << c;
                }
        }
}

TEST(Composite, InputsOfDifferentFrameSizesAreRefusedNamingBoth)
{
    NodeHarness n("Composite");
    n.input("A", filled(64, 48, Box2i{0, 0, 8, 8}, 1, 1, 1, 1)).input("B", filled(96, 54, Box2i{0, 0, 96, 54}, 0, 0, 0, 1));
    EXPECT_EQ(errorMessage([&] { n.evaluate(); }),
              "node 'subject' at frame 1: input 'A' is 64 x 48 but input 'B' is 96 x 54: both inputs must have the same frame size");
}

namespace {

// Images for a graph: test_Image with "index" i is images[i].
std::vector<Image> images;
class TestImage final : public NodeType {
    const Param<int> index_ = add(intParam("index", 0, 0, 100, "which image"));

public:
    TestImage() : NodeType("test_Image", 1, "one of the test's images") { addOutput({"out", imagePort, false, "the image"}); }
    Box2i format(const Context&) const override { return {0, 0, 20, 10}; }
    Result compute(const Context& ctx, int) const override
    {
        const Image& img = images.at(size_t(ctx.get(index_)));
        return Result::image(img.windowed(intersect(img.dataWindow(), ctx.region())));
    }
};

// a over (s `inner` b), the two Composites in one graph.
const char* layered = R"({"kage": 1, "nodes": {
  "a": {"type": "test_Image", "params": {"index": 0}},
  "s": {"type": "test_Image", "params": {"index": 1}},
  "b": {"type": "test_Image", "params": {"index": 2}},
  "under": {"type": "Composite", "inputs": {"A": "s", "B": "b"}, "params": {"operation": "INNER"}},
  "preview": {"type": "Composite", "inputs": {"A": "a", "B": "under"}}
}})";

} // namespace

// A layer over a Composite of a layer over its background is made in one pass (the Composite
// behind computes nothing), and is bit for bit the two Composites one after the other, whatever
// the three windows and the region; another inner operation is not folded.
TEST(Composite, OverAnOverIsOnePassAndTheTwoCompositesBitForBit)
{
    Registry registry(&Registry::global());
    registry.add(std::make_unique<TestImage>());
    const std::vector<std::array<Box2i, 3>> windows = {
        {{{2, 2, 6, 6}, {4, 0, 20, 10}, {0, 0, 20, 10}}},  // the shot: B the frame
        {{{0, 0, 20, 10}, {5, 3, 9, 7}, {6, 2, 14, 8}}},   // A over everything
        {{{0, 0, 5, 4}, {5, 4, 12, 10}, {12, 0, 20, 3}}},  // apart, gaps between
        {{{3, 1, 15, 3}, {1, 6, 18, 9}, {4, 4, 4, 4}}},    // B empty
        {{{1, 1, 4, 9}, {2, 2, 8, 8}, {0, 5, 20, 6}}},     // A beyond S and B
    };
    const std::vector<Box2i> regions = {Box2i{-4, -4, 24, 14}, Box2i{3, 2, 11, 9}};
    for (const std::string inner : {"over", "plus"})
        for (const auto& [wa, ws, wb] : windows)
            for (const Box2i& region : regions) {
                images = {filled(20, 10, wa, 0.4f, 0.2f, 0.1f, 0.5f), filled(20, 10, ws, 0.05f, 0.1f, 0.15f, 0.3f),
                          filled(20, 10, wb, 0.1f, 0.3f, 0.5f, 0.75f)};
                for (int y = 0; y < 10; ++y)  // varied values, so that an order of operations shows
                    for (int x = 0; x < 20; ++x)
                        for (Image& img : images)
                            if (img.dataWindow().contains(Box2i{x, y, x + 1, y + 1})) img.pixel(x, y)[0] *= 1 + 0.13f * float(x * 7 + y % 3);
                std::string text = layered;
                text.replace(text.find("INNER"), 5, inner);
                const Graph g = parseGraph(text, "layered.kage", registry);
                const ExecGraph exec = compile(g, registry);
                Cache cache;
                Evaluator e(exec, cache);
                const ImagePtr folded = e.pullImage(*exec.resolve("preview"), 1, region);
                const bool fold = inner == "over";
                const auto counts = e.computeCounts();
                EXPECT_EQ(counts.count("under") ? counts.at("under") : 0, fold ? 0 : 1) << inner;
                EXPECT_EQ(counts.at("preview"), 1);
                // The same two Composites with the first one's result handed over as an image.
                Cache other;
                const ImagePtr under = Evaluator(exec, other).pullImage(*exec.resolve("under"), 1, region);
                NodeHarness n("Composite");
                n.input("A", images[0]).input("B", *under);
                const ImagePtr twoSteps = n.evaluateRegion(region);
                ASSERT_EQ(folded->dataWindow(), twoSteps->dataWindow()) << inner;
                EXPECT_EQ(compare(*folded, *twoSteps).maxAbs, 0.0) << inner << " A " << wa.x0 << "," << wa.y0 << " region " << region.x0;
            }
}

// Folded, a frame size that does not match is still the one error of the Composite it belongs
// to: the one behind for its own inputs, the front one for its A against the background.
TEST(Composite, FoldedTheMismatchedFrameIsNamedByItsOwnComposite)
{
    Registry registry(&Registry::global());
    registry.add(std::make_unique<TestImage>());
    const Image small = filled(20, 10, Box2i{0, 0, 20, 10}, 0.1f, 0.1f, 0.1f, 1.0f);
    const Image large = filled(30, 12, Box2i{0, 0, 30, 12}, 0.1f, 0.1f, 0.1f, 1.0f);
    std::string text = layered;
    text.replace(text.find("INNER"), 5, "over");
    const Graph g = parseGraph(text, "layered.kage", registry);
    const ExecGraph exec = compile(g, registry);
    const auto pullPreview = [&] {
        Cache cache;
        (void)Evaluator(exec, cache).pullImage(*exec.resolve("preview"), 1);
    };
    images = {small, large, small};  // S does not match B
    EXPECT_EQ(errorMessage(pullPreview),
              "node 'under' at frame 1: input 'A' is 30 x 12 but input 'B' is 20 x 10: both inputs must have the same frame size");
    images = {large, small, small};  // A does not match the background
    EXPECT_EQ(errorMessage(pullPreview),
              "node 'preview' at frame 1: input 'A' is 30 x 12 but input 'B' is 20 x 10: both inputs must have the same frame size");
}
