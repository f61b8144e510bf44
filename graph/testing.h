#pragma once
// Public (SDK), installed as <kage/graph/testing.h>: it stays as it is within a plugin API
// version (KAGE_PLUGIN_API_VERSION, <kage/plugin.h>). What it promises:
//
// Node-level testing, for kage's own nodes and for users' nodes alike: make a node from its type
// name and parameters, feed its inputs with images (constant or per frame), evaluate it at a frame,
// and compare the result with tolerances. It drives the real engine (hashing, caching,
// pass-through), so it also counts computations and exposes hashes for invalidation tests.
//
//   kage::testing::NodeHarness blur("Blur");
//   blur.set("sigma", "2").input("in", someImage);
//   kage::ImagePtr out = blur.evaluate();
//   EXPECT_LT(kage::testing::compare(*out, expected).maxAbs, 1e-3);
#include "core/cache.h"
#include "core/error.h"
#include "core/image.h"
#include "graph/node_type.h"

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace kage {
class Registry;
struct Graph;
class ExecGraph;
class Evaluator;
}

namespace kage::testing {

using ImageSequence = std::function<Image(double frame)>;

class NodeHarness {
public:
    // The type is looked up in `registry` (the built-ins, and whatever a user registered there).
    explicit NodeHarness(const std::string& type);
    NodeHarness(const std::string& type, const Registry& registry);
    ~NodeHarness();
    NodeHarness(const NodeHarness&) = delete;
    NodeHarness& operator=(const NodeHarness&) = delete;

    // A parameter value written as in a graph file: "2", "[1, 0.5, 0]", "\"over\"" or over,
    // "auto", {"keys": [[1, 0], [10, 5]]}. Throws kage::Error naming the parameter.
    NodeHarness& set(const std::string& param, const std::string& value);
    NodeHarness& set(const std::string& param, double value);
    NodeHarness& input(const std::string& port, Image image);
    // An input that changes over frames; `range` is the frames it reports having.
    NodeHarness& input(const std::string& port, ImageSequence sequence, std::optional<FrameRange> range = std::nullopt);
    NodeHarness& disconnect(const std::string& port);
    // Proxy rendering (Evaluator::setProxy): 1, 2 or 4. The fed images are downsampled as Read
    // downsamples files, and parameters in pixels divided, so a node's proxy result can be held
    // to its full result box-filtered.
    NodeHarness& proxy(int factor);

    // The whole picture (the output's frame grown by `overscan`), or a region of interest of it.
    ImagePtr evaluate(double frame = 1, int overscan = 0);
    ImagePtr evaluateRegion(const Box2i& region, double frame = 1);
    // The image at one named output of the node.
    ImagePtr evaluateOutput(const std::string& output, double frame = 1, int overscan = 0);
    // Runs an output node (Write) at a frame; relative files go to `outputDir`.
    void execute(double frame = 1, const std::string& outputDir = "");
    Hash hash(double frame = 1);
    // The hash of what feeds `port`, as the engine sees it.
    Hash inputHash(const std::string& port, double frame = 1);
    // The frames the node has material for (NodeType::frameRange), as a render sees them.
    std::optional<FrameRange> frameRange();
    // How many times the node under test computed, over every evaluate() so far.
    int computeCount() const;
    Cache& cache() { return cache_; }

private:
    struct Impl;
    void rebuild();
    void dropEvaluator();
    std::unique_ptr<Impl> impl_;
    Cache cache_;
};

// Content hash of an image: frame, data window and pixels.
Hash imageHash(const Image& image);

struct Difference {
    double maxAbs = 0;   // over all channels and the union of the data windows
    double meanAbs = 0;  // per channel value, over the union of the data windows
    bool framesDiffer = false;
};
Difference compare(const Image& a, const Image& b);

// Intersection over union of the masks channel >= level of two images.
double maskIoU(const Image& a, const Image& b, int channel, double level);

// A fresh folder (under $KAGE_TEST_TMP, else the system's temporary folder), removed with all it
// holds when the object goes: for tests that read and write files.
class TempDir {
public:
    explicit TempDir(const std::string& prefix = "kage_test");
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const;
    // Writes `text` to `name` in the folder and returns its path.
    std::string write(const std::string& name, const std::string& text) const;

private:
    std::string path_;
};

// The message of the kage::Error that `f` throws; a test failure (and "") when it throws nothing
// or something else.
template <class F>
std::string errorMessage(F&& f)
{
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("<not a kage::Error: ") + e.what() + ">";
    }
    return "<no error>";
}

// A frame of the given size filled with one premultiplied RGBA value over `window`.
Image filled(int width, int height, Box2i window, float r, float g, float b, float a);

} // namespace kage::testing
