// Laziness, content-hashed cache keys and invalidation, proven by counting computations.
#include "core/error.h"
#include "core/image_io.h"
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace kage;
namespace fs = std::filesystem;

namespace {

// A folder with a short character sequence (frames 1-3, the same drawing on 1 and 2) and a plate.
class EvaluatorTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        const auto file = [&](int f) { return dir / ("walk." + std::to_string(1000 + f).substr(1) + ".exr"); };
        for (int f : {1, 3}) {
            const int x = f == 3 ? 40 : 30;
            Image img = kage::testing::filled(96, 64, Box2i{x, 20, x + 12, 50}, 0.8f, 0.2f, 0.1f, 1.0f);
            writeImage(file(f).string(), {{"", &img}});
        }
        // The held drawing is the same file again, as an exported sequence on twos has it. (Written
        // a second time it would differ: OpenEXR stamps the time of writing into the header.)
        fs::copy_file(file(1), file(2));
        const std::string text = R"({
  "kage": 1,
  "nodes": {
    "character": {"type": "Read", "params": {"file": "walk.###.exr"}},
    "background": {"type": "Constant", "params": {"width": 96, "height": 64}},
    "shadow": {"type": "Group", "file": "shadow.kage", "inputs": {"source": "character"},
               "params": {"simplify_sigma": 1.0, "blur_sigma": 1.0, "map_resolution": 256}},
    "under": {"type": "Composite", "inputs": {"A": "shadow", "B": "background"}},
    "preview": {"type": "Composite", "inputs": {"A": "character", "B": "under"}}
  }
})";
        graph = parseGraph(text, (dir / "shot.kage").string(), Registry::global());
        rebuild();
    }

    void rebuild()
    {
        exec = std::make_unique<ExecGraph>(compile(graph, Registry::global()));
        eval = std::make_unique<Evaluator>(*exec, cache);
    }

    ImagePtr pull(const std::string& node, double frame)
    {
        return eval->pullImage(*exec->resolve(node), frame, 0);
    }

    // Computations since the last call, by node path, for the nodes that computed.
    std::map<std::string, int> computed()
    {
        std::map<std::string, int> out;
        for (const auto& [path, n] : eval->computeCounts())
            if (n) out[path] = n;
        eval->resetCounts();
        return out;
    }

    void set(const std::string& assignment)
    {
        applySet(graph, Registry::global(), assignment);
        rebuild();  // the cache survives: its keys are content, not node identity
    }

    kage::testing::TempDir tmp{"kage_eval"};
    fs::path dir{tmp.path()};
    Graph graph;
    Cache cache;
    std::unique_ptr<ExecGraph> exec;
    std::unique_ptr<Evaluator> eval;
};

using Counts = std::map<std::string, int>;

Value number(double x)
{
    Value v;
    v.v = {x, 0, 0};
    return v;
}

} // namespace

TEST_F(EvaluatorTest, PullingOneOutputComputesExactlyWhatItDependsOn)
{
    pull("character", 1);
    EXPECT_EQ(computed(), (Counts{{"character", 1}}));
    pull("shadow", 1);
    EXPECT_EQ(computed(), (Counts{{"shadow/simplify", 1}, {"shadow/project", 1}, {"shadow/blur", 1}, {"shadow/color", 1}}));
}

TEST_F(EvaluatorTest, EditingALightParameterRecomputesOnlyTheShadowAndDownstream)
{
    pull("preview", 1);
    computed();
    set("shadow.light_azimuth=70");
    pull("preview", 1);
    // The preview (the character over `under`, the shadow over the background) makes both
    // Composites in one pass: `under` computes nothing (nodes/composite.cpp).
    EXPECT_EQ(computed(), (Counts{{"shadow/project", 1}, {"shadow/blur", 1}, {"shadow/color", 1}, {"preview", 1}}))
        << "Read, AlphaSimplify and the background must come from the cache";
}

TEST_F(EvaluatorTest, EditingDownstreamKeepsEverythingUpstream)
{
    pull("preview", 1);
    computed();
    set("shadow.opacity=0.3");
    pull("preview", 1);
    EXPECT_EQ(computed(), (Counts{{"shadow/color", 1}, {"preview", 1}}));  // `under` folded into the preview
}

TEST_F(EvaluatorTest, EqualFramesShareOneCacheEntry)
{
    // Frames 1 and 2 hold the same drawing (animation on twos) in two files: Read hashes the
    // content, so every key is the same and nothing is computed again.
    pull("preview", 1);
    computed();
    pull("preview", 2);
    EXPECT_TRUE(computed().empty());
    // Frame 3 moved: everything downstream of the character is new.
    pull("preview", 3);
    const Counts c = computed();
    EXPECT_EQ(c.count("background"), 0u);
    EXPECT_EQ(c.at("shadow/project"), 1);
}

TEST_F(EvaluatorTest, HashesDependOnContentNotNodeIdentity)
{
    // A second, identically configured shadow group shares every result with the first.
    graph.nodes["shadow2"] = graph.nodes["shadow"];
    graph.nodes["shadow2"].name = "shadow2";
    rebuild();
    EXPECT_EQ(eval->hash(*exec->resolve("shadow"), 1), eval->hash(*exec->resolve("shadow2"), 1));
    pull("shadow", 1);
    computed();
    pull("shadow2", 1);
    EXPECT_TRUE(computed().empty());
}

TEST_F(EvaluatorTest, TheFrameNumberAloneIsNotInTheKey)
{
    EXPECT_EQ(eval->hash(*exec->resolve("shadow"), 1), eval->hash(*exec->resolve("shadow"), 2));
    EXPECT_NE(eval->hash(*exec->resolve("shadow"), 1), eval->hash(*exec->resolve("shadow"), 3));
}

TEST_F(EvaluatorTest, KeyedParametersChangeTheKeyOnlyWhereTheyChangeValue)
{
    set("shadow.light_azimuth={\"keys\": [[1, 30, \"constant\"], [2, 30, \"linear\"], [3, 60]]}");
    const Hash h1 = eval->hash(*exec->resolve("shadow"), 1);
    const Hash h2 = eval->hash(*exec->resolve("shadow"), 2);
    EXPECT_EQ(h1, h2);  // same drawing, same azimuth
    set("shadow.light_azimuth={\"keys\": [[1, 30], [2, 45]]}");
    EXPECT_NE(eval->hash(*exec->resolve("shadow"), 1), eval->hash(*exec->resolve("shadow"), 2));
}

// The compiled graph points at the document's values, so an application may edit a value in place
// and pull again with the same evaluator: no hash of the first pull may outlive it.
TEST_F(EvaluatorTest, AParameterEditedInPlaceIsSeenByTheNextPullWithNothingToInvalidate)
{
    const Source shadow = *exec->resolve("shadow");
    const Hash before = eval->hash(shadow, 1);
    const ImagePtr first = eval->pullImage(shadow, 1, 0);
    computed();
    graph.nodes.at("shadow").params.at("blur_sigma").setConstant(number(4.0));
    EXPECT_NE(eval->hash(shadow, 1), before);
    const ImagePtr second = eval->pullImage(shadow, 1, 0);
    // The wider blur asks the projection for a larger region; Read and AlphaSimplify stay cached.
    EXPECT_EQ(computed(), (Counts{{"shadow/project", 1}, {"shadow/blur", 1}, {"shadow/color", 1}}));
    EXPECT_GT(kage::testing::compare(*first, *second).maxAbs, 0.01);
    // What a fresh evaluator of the edited graph gives, to the last bit.
    Cache fresh;
    const ImagePtr expected = Evaluator(*exec, fresh).pullImage(shadow, 1, 0);
    EXPECT_EQ(kage::testing::compare(*second, *expected).maxAbs, 0.0);
    // Set back, the key is the first one again.
    graph.nodes.at("shadow").params.at("blur_sigma").setConstant(number(1.0));
    EXPECT_EQ(eval->hash(shadow, 1), before);
}

// The harness edits a value it already holds in place, keeping its evaluator.
TEST(EvaluatorHarness, AValueSetAgainIsSeenByTheNextEvaluate)
{
    kage::testing::NodeHarness blur("Blur");
    blur.input("in", kage::testing::filled(32, 32, Box2i{12, 12, 20, 20}, 1, 1, 1, 1)).set("sigma", 1.0);
    const Hash h1 = blur.hash();
    const ImagePtr narrow = blur.evaluate();
    blur.set("sigma", 3.0);
    EXPECT_NE(blur.hash(), h1);
    const ImagePtr wide = blur.evaluate();
    EXPECT_EQ(blur.computeCount(), 2);
    EXPECT_GT(wide->dataWindow().area(), narrow->dataWindow().area());
    kage::testing::NodeHarness fresh("Blur");
    fresh.input("in", kage::testing::filled(32, 32, Box2i{12, 12, 20, 20}, 1, 1, 1, 1)).set("sigma", 3.0);
    EXPECT_EQ(kage::testing::compare(*wide, *fresh.evaluate()).maxAbs, 0.0);
    blur.set("sigma", 1.0);
    EXPECT_EQ(blur.hash(), h1);
    EXPECT_EQ(kage::testing::compare(*blur.evaluate(), *narrow).maxAbs, 0.0);
    EXPECT_EQ(blur.computeCount(), 2) << "sigma 1 again is the first result, from the cache";
}

TEST_F(EvaluatorTest, PassThroughNodesShareTheirInputsHash)
{
    set("shadow.blur_sigma=0");
    // With no blur the group's blur step hands on the projection: same key, nothing computed for it.
    const int project = exec->find("shadow/project");
    const int blur = exec->find("shadow/blur");
    EXPECT_EQ(eval->hash(Source{blur, 0}, 1), eval->hash(Source{project, 0}, 1));
    pull("shadow", 1);
    EXPECT_EQ(computed().count("shadow/blur"), 0u);
}

TEST_F(EvaluatorTest, TheShadowsBoundaryLineIsOffUntilItHasAWidth)
{
    // Off (boundary_width 0, the default) the group's output is its colour step's, hash and all;
    // on, the line is drawn over it, also where it meets the character alone.
    const int color = exec->find("shadow/color");
    const Hash plain = eval->hash(Source{color, 0}, 1);
    EXPECT_EQ(eval->hash(*exec->resolve("shadow"), 1), plain);
    const ImagePtr before = pull("shadow", 1);
    EXPECT_EQ(computed().count("shadow/boundary"), 0u);
    // The line asks for the shadow a little beyond the frame: computed once more, over that.
    set("shadow.boundary_width=2");
    pull("shadow", 1);
    EXPECT_EQ(computed().count("shadow/boundary"), 1u);
    // A drag of the width, or its colour, draws the line anew over the shadow as it was.
    set("shadow.boundary_width=3");
    set("shadow.boundary_color=[1, 0, 0]");
    const ImagePtr lined = pull("shadow", 1);
    EXPECT_EQ(computed(), (Counts{{"shadow/boundary", 1}}));
    EXPECT_GT(kage::testing::compare(*lined, *before).maxAbs, 0.5);
    set("shadow.boundary_where=contact");
    const ImagePtr contact = pull("shadow", 1);
    EXPECT_EQ(computed(), (Counts{{"shadow/boundary", 1}}));
    EXPECT_GT(kage::testing::compare(*contact, *lined).maxAbs, 0.1);  // less of the line
}

TEST_F(EvaluatorTest, ATinyCacheStillGivesTheSameImages)
{
    const ImagePtr big = pull("preview", 3);
    Cache tiny(1);  // holds nothing
    Evaluator e(*exec, tiny);
    const ImagePtr small = e.pullImage(*exec->resolve("preview"), 3, 0);
    EXPECT_EQ(kage::testing::compare(*big, *small).maxAbs, 0.0);
    EXPECT_EQ(tiny.bytes(), 0u);
}

TEST_F(EvaluatorTest, AnErrorNamesTheNodeAndFrame)
{
    try {
        pull("preview", 9);
        FAIL() << "frame 9 is missing";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("node 'character' at frame 9"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("walk.009.exr"), std::string::npos) << e.what();
    }
}

// What a result served from the cache is made of stays in the cache with it (Cache::refresh): a
// preview pulled again and again (a hit each time) while other work fills the cache does not let
// the character and background it was computed from age out under it, so a light edit after
// that takes them from the cache.
TEST_F(EvaluatorTest, AResultServedAgainAndAgainKeepsWhatItIsMadeOf)
{
    (void)pull("preview", 3);
    (void)computed();
    const size_t filler = cache.bytes() / 4 + 1;
    cache.setBudget(cache.bytes() + filler);
    for (int i = 0; i < 12; ++i) {
        (void)pull("preview", 3);
        cache.insert(Hasher().append("other work").append(i).finish(), std::make_shared<const int>(i), filler);
    }
    EXPECT_EQ(computed(), Counts{}) << "every pull of the preview was a hit";
    set("shadow.light_azimuth=70");
    (void)pull("preview", 3);
    const Counts c = computed();
    EXPECT_EQ(c.count("character"), 0u);
    EXPECT_EQ(c.count("background"), 0u);
    EXPECT_EQ(c.at("preview"), 1);
}
