// Multiplane: pass-through at the image plane, parallax by exactly D / (D + z), the layers' order
// by distance, the resampling against OpenImageIO's warp and the compositing against its over,
// a wide plate read only where the camera looks, motion blur, hashes, keys and proxies.
#include "graph/evaluator.h"
#include "graph/format.h"
#include "graph/registry.h"
#include "graph/testing.h"
#include "oiio_image.h"

#include <OpenImageIO/imagebufalgo.h>
#include <Imath/ImathMatrix.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

using namespace kage;
using namespace kage::testing;

namespace {

constexpr int W = 64, H = 48;

// A smooth, soft-edged drawing with varying colour.
Image blob(double cx = 30, double cy = 24)
{
    Image img(Box2i{0, 0, W, H}, Box2i{6, 4, 58, 44});
    for (int y = 4; y < 44; ++y)
        for (int x = 6; x < 58; ++x) {
            const double d = std::hypot((x + 0.5 - cx) / 20.0, (y + 0.5 - cy) / 15.0);
            const float a = float(std::clamp((1.0 - d) * 3.0, 0.0, 1.0));
            float* p = img.pixel(x, y);
            p[0] = a * float(x) / W, p[1] = a * float(y) / H, p[2] = a * 0.5f, p[3] = a;
        }
    return img;
}

// An opaque plate of `width`, smooth across so that resampling it is well-behaved.
Image plate(int width = W)
{
    Image img(Box2i{0, 0, width, H}, Box2i{0, 0, width, H});
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < width; ++x) {
            float* p = img.pixel(x, y);
            p[0] = 0.3f + 0.2f * float(std::sin(x * 0.2)), p[1] = 0.4f, p[2] = 0.2f + 0.5f * float(y) / H, p[3] = 1;
        }
    return img;
}

double worstShifted(const Image& a, const Image& b, int dx, const Box2i& over)
{
    double worst = 0;
    for (int y = over.y0; y < over.y1; ++y)
        for (int x = over.x0; x < over.x1; ++x)
            for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(a.at(x, y, c) - b.at(x + dx, y, c))));
    return worst;
}

// A plate that counts the pixels it is asked to compute.
std::atomic<long> platePixels{0};
class CountingPlate final : public NodeType {
public:
    CountingPlate() : NodeType("test_CountingPlate", 1, "a wide plate that counts its computed pixels")
    {
        addOutput({"out", imagePort, false, "the plate"});
    }
    Box2i format(const Context&) const override { return {0, 0, 8 * W, H}; }
    Result compute(const Context& ctx, int) const override
    {
        const Image whole = plate(8 * W);
        const Box2i win = intersect(ctx.region(), whole.frame());
        platePixels += long(win.area());
        Image out(whole.frame(), win);
        for (int y = win.y0; y < win.y1; ++y) whole.copyRow(y, win.x0, win.x1, out.row(y));
        return Result::image(std::move(out));
    }
};

// A plate as a PNG is read: decoded whole whatever region is asked, far wider than the view. It
// keeps the region it was last asked for.
Box2i wholePlateAsked;
class WholePlate final : public NodeType {
public:
    static constexpr int width = 64 * W;
    WholePlate() : NodeType("test_WholePlate", 1, "a wide plate computed whole for any region")
    {
        addOutput({"out", imagePort, false, "the plate"});
    }
    Box2i format(const Context&) const override { return {0, 0, width, H}; }
    Result compute(const Context& ctx, int) const override
    {
        wholePlateAsked = ctx.region();
        return Result::image(plate(width));
    }
};

// A camera of 64 x 48 over the counting plate, with these parameters besides (JSON members).
Graph cameraOverThePlate(const Registry& registry, const std::string& params)
{
    return parseGraph(R"({"kage": 1, "nodes": {
      "plate": {"type": "test_CountingPlate"},
      "camera": {"type": "Multiplane", "inputs": {"layer0": "plate"}, "params": {"width": 64, "height": 48, )" +
                          params + "}}}}",
                      "wide.kage", registry);
}

// The camera pulled once with the plate's count reset: the picture on screen before a pan.
void pullCamera(const Graph& g, const Registry& registry, Cache& cache)
{
    platePixels = 0;
    const ExecGraph exec = compile(g, registry);
    (void)Evaluator(exec, cache).pullImage(*exec.resolve("camera"), 1);
}

} // namespace

TEST(Multiplane, OneLayerAtTheImagePlaneIsItsInput)
{
    NodeHarness n("Multiplane");
    n.input("layer0", blob()).set("width", double(W)).set("height", double(H)).set("filter", "lanczos3");
    EXPECT_EQ(n.hash(), n.inputHash("layer0"));
    EXPECT_EQ(compare(*n.evaluate(), blob()).maxAbs, 0.0);
    EXPECT_EQ(n.computeCount(), 0);
    n.set("camera_distance", 300.0);  // no parallax at the image plane, whatever D
    EXPECT_EQ(n.hash(), n.inputHash("layer0"));
    n.set("pan", "[1, 0]");
    EXPECT_NE(n.hash(), n.inputHash("layer0"));
}

TEST(Multiplane, APanMovesALayerByZoomTimesDOverDPlusZ)
{
    // D = 100: layers at 0, 100 and 300 move by 1, 1/2 and 1/4 of the pan (times the zoom).
    for (const auto& [z, zoom, shift] : {std::tuple{0.0, 1.0, 24}, {100.0, 1.0, 12}, {300.0, 1.0, 6}, {300.0, 2.0, 12}}) {
        NodeHarness n("Multiplane");
        n.input("layer0", blob()).set("width", double(W)).set("height", double(H)).set("filter", "bilinear");
        n.set("camera_distance", 100.0).set("distance_0", z).set("zoom", zoom);
        const ImagePtr still = n.evaluate(1, 40);
        n.set("pan", "[24, 0]");
        const ImagePtr panned = n.evaluate(1, 40);
        // What was at x + shift is at x: the same samples of the drawing, so equal to rounding.
        EXPECT_LT(worstShifted(*panned, *still, shift, {-30, 0, W, H}), 1e-6) << z << " " << zoom;
        EXPECT_GT(worstShifted(*panned, *still, shift + 1, {-30, 0, W, H}), 0.01) << z << " " << zoom;
    }
}

TEST(Multiplane, AFarLayerIsScaledAboutTheCentreAsOpenImageIOsWarp)
{
    // D = 600, z = 200: k = 3/4, times zoom 1.2 is 0.9 about (32, 24), and the pan [4, -2] moves
    // it by -0.9 [4, -2]. OpenImageIO's warp takes the matrix for row vectors.
    const double s = 0.9, cx = 32, cy = 24;
    const Imath::M33f m(float(s), 0, 0, 0, float(s), 0, float(cx - s * cx - s * 4), float(cy - s * cy + s * 2), 1);
    NodeHarness n("Multiplane");
    n.input("layer3", blob()).set("width", double(W)).set("height", double(H)).set("filter", "cubic");
    n.set("camera_distance", 600.0).set("distance_3", 200.0).set("zoom", 1.2).set("pan", "[4, -2]");
    const ImagePtr out = n.evaluate();
    OIIO::ImageBuf src = toImageBuf(blob());
    const OIIO::ImageBuf ref = OIIO::ImageBufAlgo::warp(src, m, "catmull-rom", 4, false, OIIO::ImageBuf::WrapBlack, OIIO::ROI(0, W, 0, H, 0, 1, 0, 4));
    ASSERT_FALSE(ref.has_error()) << ref.geterror();
    // As Transform's test: the filters' tails and OpenImageIO's float arithmetic on this smooth
    // drawing; a wrong centre or scale gives differences near 0.3.
    EXPECT_LT(compare(*out, fromImageBuf(ref)).maxAbs, 5e-3);
}

TEST(Multiplane, LayersAreCompositedFarToNearByDistance)
{
    const Image red = filled(W, H, {10, 10, 40, 40}, 0.8f, 0, 0, 0.8f);
    const Image green = filled(W, H, {24, 20, 54, 44}, 0, 0.5f, 0, 0.5f);
    NodeHarness n("Multiplane");
    n.input("layer0", red).input("layer1", green).set("width", double(W)).set("height", double(H)).set("filter", "impulse");
    // Equal distances keep the input order: layer1 over layer0, as OpenImageIO's over has it.
    const Image both = *n.evaluate();
    const OIIO::ImageBuf ref = OIIO::ImageBufAlgo::over(toImageBuf(green), toImageBuf(red));
    EXPECT_LT(compare(both, fromImageBuf(ref)).maxAbs, 1e-6);
    EXPECT_EQ(both.dataWindow(), (Box2i{10, 10, 54, 44}));
    // layer1 moved behind (and seen halved): layer0 over layer1.
    n.set("camera_distance", 100.0).set("distance_1", 100.0);
    NodeHarness far("Multiplane");
    far.input("layer1", green).set("width", double(W)).set("height", double(H)).set("filter", "impulse");
    far.set("camera_distance", 100.0).set("distance_1", 100.0);
    const ImagePtr farGreen = far.evaluate();
    const OIIO::ImageBuf swapped = OIIO::ImageBufAlgo::over(toImageBuf(red), toImageBuf(*farGreen));
    EXPECT_LT(compare(*n.evaluate(), fromImageBuf(swapped)).maxAbs, 1e-6);
    EXPECT_FLOAT_EQ(n.evaluate()->at(35, 30, 0), 0.8f);  // red in front where both are
}

TEST(Multiplane, APlateWiderThanTheFrameIsReadOnlyWhereTheCameraLooks)
{
    // A plate 8 frames wide, centred on the frame: pan 192 moves the camera's view to plate
    // columns [416, 480) (the plate's centre is at 256, the frame's view of it from 224).
    Registry registry(&Registry::global());
    registry.add(std::make_unique<CountingPlate>());
    const std::string text = R"({"kage": 1, "nodes": {
      "plate": {"type": "test_CountingPlate"},
      "camera": {"type": "Multiplane", "inputs": {"layer0": "plate"},
                 "params": {"width": 64, "height": 48, "filter": "bilinear", "pan": [192, 0]}}}})";
    const Graph g = parseGraph(text, "wide.kage", registry);
    const ExecGraph exec = compile(g, registry);
    Cache cache;
    Evaluator e(exec, cache);
    platePixels = 0;
    const ImagePtr out = e.pullImage(*exec.resolve("camera"), 1);
    // The frame's pixels and the filter's reach (a pixel or two a side), out to the 32-pixel grid
    // (resample.h's snappedToGrid): columns [384, 512), a quarter of the plate.
    EXPECT_GE(platePixels, W * H);
    EXPECT_LE(platePixels, 2 * W * H);
    const Image whole = plate(8 * W);
    EXPECT_EQ(out->dataWindow(), (Box2i{0, 0, W, H}));
    EXPECT_LT(worstShifted(*out, whole, 416, {0, 0, W, H}), 1e-6);
}

// A pan of a few pixels a step asks the plate for the region the step before asked for (snapped
// to the grid), which the cache serves: the plate computes nothing, the camera moves, and the
// image is the plate shifted as before.
TEST(Multiplane, APanOfAFewPixelsTakesThePlateFromTheCache)
{
    Registry registry(&Registry::global());
    registry.add(std::make_unique<CountingPlate>());
    Graph g = cameraOverThePlate(registry, R"("filter": "bilinear", "pan": [192, 0])");
    Cache cache;
    pullCamera(g, registry, cache);
    const long first = platePixels;
    const Image whole = plate(8 * W);
    for (int pan : {196, 200, 204}) {
        applySet(g, registry, "camera.pan=[" + std::to_string(pan) + ", 0]");
        const ExecGraph exec = compile(g, registry);
        Evaluator e(exec, cache);
        const ImagePtr out = e.pullImage(*exec.resolve("camera"), 1);
        EXPECT_EQ(platePixels, first) << "pan " << pan;
        EXPECT_EQ(e.computeCounts().at("camera"), 1) << "pan " << pan;
        EXPECT_LT(worstShifted(*out, whole, 416 + pan - 192, {0, 0, W, H}), 1e-6) << "pan " << pan;
    }
    // Back past the grid line (plate columns before 384), the plate computes the columns it adds.
    applySet(g, registry, "camera.pan=[150, 0]");
    const ExecGraph exec = compile(g, registry);
    (void)Evaluator(exec, cache).pullImage(*exec.resolve("camera"), 1);
    EXPECT_GT(platePixels, first);
}

TEST(Multiplane, APanAlongXKeepsEachLayersPassAlongColumns)
{
    // A far plate (at distance 300: scaled, so resampled, not copied) panned by fractions of a
    // pixel, within one cell of the grid its region is asked on (the plate computes nothing
    // again). The first pull marks the plate's pass along columns as asked for, the second keeps
    // it, and from then on a step filters it along rows: it adds one entry to the cache (the
    // picture) and no pass. Every picture is a cold cache's, bit for bit.
    Registry registry(&Registry::global());
    registry.add(std::make_unique<CountingPlate>());
    Graph g = cameraOverThePlate(registry, R"("filter": "cubic", "distance_0": 300, "pan": [190.25, 0])");
    Cache cache;
    pullCamera(g, registry, cache);
    long first = platePixels;
    size_t entries = cache.entries();
    for (const char* pan : {"190.5", "190.75", "191.5", "192.125"}) {
        applySet(g, registry, std::string("camera.pan=[") + pan + ", 0]");
        const ExecGraph exec = compile(g, registry);
        const ImagePtr out = Evaluator(exec, cache).pullImage(*exec.resolve("camera"), 1);
        ASSERT_EQ(platePixels, first) << "pan " << pan << " left the grid's cell: the test asks nothing of the pass";
        const bool keeps = std::string(pan) == "190.5";  // the pass asked for a second time
        EXPECT_EQ(cache.entries(), entries + (keeps ? 2 : 1)) << "pan " << pan;
        entries = cache.entries();
        Cache cold;
        const ImagePtr fresh = Evaluator(exec, cold).pullImage(*exec.resolve("camera"), 1);
        first = platePixels;  // what the cold cache computed
        ASSERT_EQ(out->dataWindow(), fresh->dataWindow());
        EXPECT_EQ(compare(*out, *fresh).maxAbs, 0.0) << "pan " << pan;
    }
}

// A plate decoded whole (64 frames wide) keeps a pass along columns of the columns asked of it
// and as many again on either side, not of its whole width: the second pull's new bytes are the
// picture and that bounded pass.
TEST(Multiplane, APlateDecodedWholeKeepsAPassAboutTheView)
{
    Registry registry(&Registry::global());
    registry.add(std::make_unique<WholePlate>());
    Graph g = parseGraph(R"({"kage": 1, "nodes": {
      "plate": {"type": "test_WholePlate"},
      "camera": {"type": "Multiplane", "inputs": {"layer0": "plate"},
                 "params": {"width": 64, "height": 48, "filter": "cubic", "distance_0": 300, "pan": [190.25, 0]}}}})",
                       "whole.kage", registry);
    Cache cache;
    const auto pull = [&] {
        const ExecGraph exec = compile(g, registry);
        return Evaluator(exec, cache).pullImage(*exec.resolve("camera"), 1);
    };
    (void)pull();  // the plate decoded, its pass marked as asked for
    const Box2i asked = wholePlateAsked;
    ASSERT_LT(3 * asked.width(), WholePlate::width) << "the bound would be the plate's width: the test shows nothing";
    const size_t entries = cache.entries(), bytes = cache.bytes();
    applySet(g, registry, "camera.pan=[190.5, 0]");
    const ImagePtr out = pull();  // the same pass asked for again: kept
    ASSERT_EQ(wholePlateAsked, asked) << "the plate was asked again: the pan left the grid's cell";
    ASSERT_EQ(cache.entries(), entries + 2);  // the picture and the pass
    const size_t pass = cache.bytes() - bytes - out->bytes();
    const size_t rowBytes = size_t(H) * 4 * sizeof(float);  // a column of the pass: the output's rows at most
    EXPECT_GT(pass, size_t(asked.width()) * rowBytes / 2);
    EXPECT_LE(pass, size_t(3 * asked.width()) * rowBytes + 1024);
}

// An edited layer (a character's shadow in a light drag) is new at every step: its pass along
// columns is asked for once and kept never. Each edit adds the layer, the composite and the
// picture, and a mark of no pixels, not the pass (which is larger than the slack allowed).
TEST(Multiplane, AnEditedLayerKeepsNoPassAlongColumns)
{
    Registry registry(&Registry::global());
    registry.add(std::make_unique<CountingPlate>());
    Graph g = parseGraph(R"({"kage": 1, "nodes": {
      "plate": {"type": "test_CountingPlate"},
      "near": {"type": "Shape", "params": {"type": "ellipse", "center": [30, 22], "size": [40, 30], "softness": 3, "width": 64, "height": 48}},
      "camera": {"type": "Multiplane", "inputs": {"layer0": "plate", "layer1": "near"},
                 "params": {"width": 64, "height": 48, "filter": "cubic", "distance_0": 200, "distance_1": 10}}}})",
                       "drag.kage", registry);
    Cache cache;
    const auto pull = [&](const char* node) {
        const ExecGraph exec = compile(g, registry);
        return Evaluator(exec, cache).pullImage(*exec.resolve(node), 1);
    };
    (void)pull("camera");
    for (const char* center : {"[31, 22]", "[32, 22.5]", "[33, 23]"}) {
        applySet(g, registry, std::string("near.center=") + center);
        const size_t entries = cache.entries(), bytes = cache.bytes();
        const ImagePtr out = pull("camera");
        const size_t added = cache.bytes() - bytes;
        EXPECT_EQ(cache.entries(), entries + 4) << center;  // the layer, the composite, the picture, the mark
        const ImagePtr layer = pull("near");  // the layer whole, as the camera took it
        const size_t pass = size_t(layer->dataWindow().width()) * 20 * 4 * sizeof(float);  // 20 rows at the least
        ASSERT_GT(pass, size_t(4096));  // far more than the slack below
        // The layer (the region asked of it holds it whole), the picture twice (the composite kept
        // and the camera's result) and the few bytes of an entry of no pixels.
        EXPECT_LE(added, layer->bytes() + 2 * out->bytes() + 256) << center << ": a pass kept";
    }
}

TEST(Multiplane, AnEditOfTheNearestLayerTakesTheLayersBehindItFromTheCache)
{
    // The plate behind, a soft ellipse in front: moving the ellipse composites it over the plate's
    // part as it was, kept with what it is made of; the plate is neither asked for nor resampled
    // again, and the picture is the one a cold cache computes.
    Registry registry(&Registry::global());
    registry.add(std::make_unique<CountingPlate>());
    const std::string text = R"({"kage": 1, "nodes": {
      "plate": {"type": "test_CountingPlate"},
      "near": {"type": "Shape", "params": {"type": "ellipse", "center": [30, 20], "size": [20, 14], "softness": 3, "width": 64, "height": 48}},
      "camera": {"type": "Multiplane", "inputs": {"layer0": "plate", "layer1": "near"},
                 "params": {"width": 64, "height": 48, "filter": "bilinear", "pan": [37.5, 0], "distance_0": 200, "distance_1": 10}}}})";
    Graph g = parseGraph(text, "stand.kage", registry);
    Cache cache;
    const auto pull = [&](Cache& c) {
        const ExecGraph exec = compile(g, registry);
        return Evaluator(exec, c).pullImage(*exec.resolve("camera"), 1);
    };
    platePixels = 0;
    const ImagePtr before = pull(cache);
    const long read = platePixels;
    EXPECT_GT(read, 0);
    applySet(g, registry, "near.center=[34, 22]");
    const ImagePtr after = pull(cache);
    EXPECT_EQ(platePixels, read);  // the plate was not asked for again
    Cache cold;
    EXPECT_EQ(compare(*after, *pull(cold)).maxAbs, 0.0);
    EXPECT_GT(compare(*after, *before).maxAbs, 0.1);  // the ellipse moved
    // Moving the plate's layer makes the part behind anew.
    applySet(g, registry, "camera.distance_0=150");
    const ImagePtr moved = pull(cache);
    Cache cold2;
    EXPECT_EQ(compare(*moved, *pull(cold2)).maxAbs, 0.0);
    EXPECT_GT(compare(*moved, *after).maxAbs, 0.01);
}

TEST(Multiplane, TheDataWindowIsTheMovedWindowWithinTheRegion)
{
    NodeHarness n("Multiplane");
    n.input("layer0", blob()).set("width", double(W)).set("height", double(H)).set("pan", "[3, -2]");
    EXPECT_EQ(n.evaluate(1, 8)->dataWindow(), (Box2i{3, 6, 55, 46}));  // a whole-pixel move: exact
    n.set("camera_distance", 100.0).set("distance_0", 100.0).set("filter", "bilinear").set("pan", "[0, 0]");
    // Halved about (32, 24): the pixel centres of [6, 58) x [4, 44) grown by the filter's reach
    // (2 input pixels) are (4.5, 2.5) to (59.5, 45.5), at (18.25, 13.25) to (45.75, 34.75).
    EXPECT_EQ(n.evaluate(1, 8)->dataWindow(), (Box2i{18, 13, 46, 35}));
    NodeHarness part("Multiplane");  // a cache of its own
    part.input("layer0", blob()).set("width", double(W)).set("height", double(H)).set("distance_0", 500.0);
    EXPECT_EQ(part.evaluateRegion({20, 10, 30, 20})->dataWindow(), (Box2i{20, 10, 30, 20}));
    NodeHarness none("Multiplane");  // no layers: an empty picture of the frame
    none.set("width", 40.0).set("height", 30.0);
    EXPECT_EQ(none.evaluate()->frame(), (Box2i{0, 0, 40, 30}));
    EXPECT_TRUE(none.evaluate()->dataWindow().empty());
}

TEST(Multiplane, MotionBlurAveragesThePanAcrossTheShutter)
{
    // A one-pixel column, the camera panning 8 pixels a frame, a 360-degree shutter, 8 samples:
    // spread over the 8 pixels it crosses, the total kept.
    Image line(Box2i{0, 0, W, H}, Box2i{30, 0, 31, H});
    for (int y = 0; y < H; ++y) line.pixel(30, y)[3] = line.pixel(30, y)[0] = 1;
    NodeHarness n("Multiplane");
    n.input("layer0", line).set("width", double(W)).set("height", double(H)).set("filter", "impulse");
    n.set("pan", R"({"keys": [[1, [0, 0], "linear"], [3, [16, 0], "linear"]]})");
    const Hash sharp = n.hash(2);
    n.set("motion_samples", 8.0).set("shutter", 360.0);
    EXPECT_NE(n.hash(2), sharp);
    const ImagePtr blurred = n.evaluate(2);
    double total = 0;
    for (int x = 0; x < W; ++x) total += blurred->at(x, 10, 3);
    EXPECT_NEAR(total, 1.0, 1e-5);
    EXPECT_EQ(blurred->dataWindow(), (Box2i{18, 0, 26, H}));
}

TEST(Multiplane, TheHashChangesExactlyWhenTheOutputWould)
{
    NodeHarness n("Multiplane");
    n.input("layer0", plate()).input("layer2", blob()).set("width", double(W)).set("height", double(H)).set("distance_0", 400.0);
    const Hash a = n.hash();
    n.set("distance_5", 100.0);  // an unconnected layer's distance
    EXPECT_EQ(n.hash(), a);
    n.set("pan", "[2, 1]");
    EXPECT_NE(n.hash(), a);
    n.set("pan", "[0, 0]");
    EXPECT_EQ(n.hash(), a);
    for (const auto& [param, value] : {std::pair{"zoom", "1.1"}, {"camera_distance", "500"}, {"distance_2", "50"}, {"filter", "lanczos3"}, {"width", "60"}}) {
        NodeHarness m("Multiplane");
        m.input("layer0", plate()).input("layer2", blob()).set("width", double(W)).set("height", double(H)).set("distance_0", 400.0);
        m.set(param, value);
        EXPECT_NE(m.hash(), a) << param;
    }
    n.input("layer2", blob(32, 24));  // an input edited
    EXPECT_NE(n.hash(), a);
}

TEST(Multiplane, KeyedParametersInterpolate)
{
    NodeHarness n("Multiplane");
    n.input("layer0", blob()).set("width", double(W)).set("height", double(H)).set("filter", "impulse");
    n.set("pan", R"({"keys": [[1, [0, 0], "linear"], [11, [-10, 0], "linear"]]})");
    EXPECT_EQ(n.evaluate(6)->dataWindow(), (Box2i{11, 4, 63, 44}));
    n.set("pan", "[0, 0]").set("camera_distance", 100.0).set("distance_0", R"({"keys": [[1, 0], [11, 200]]})");
    NodeHarness halfway("Multiplane");
    halfway.input("layer0", blob()).set("width", double(W)).set("height", double(H)).set("filter", "impulse");
    halfway.set("camera_distance", 100.0).set("distance_0", 100.0);
    EXPECT_EQ(n.hash(6), halfway.hash(6));
}

TEST(Multiplane, ProxyHalfIsTheFullResultBoxFiltered)
{
    NodeHarness n("Multiplane");
    // Soft-edged drawings: a plate's hard edge, halved, is filtered over twice the full
    // resolution's pixels at half, which no tolerance here would cover.
    n.input("layer0", blob(26, 20)).input("layer1", blob(36, 28)).set("width", double(W)).set("height", double(H)).set("filter", "bilinear");
    n.set("camera_distance", 200.0).set("distance_0", 200.0).set("pan", "[8, 4]");
    const Image full = downsample(*n.evaluate(), 2);
    const ImagePtr half = n.proxy(2).evaluate();
    EXPECT_EQ(half->frame(), full.frame());
    // The near layer moves by whole pixels at both sizes (exact); the far one is halved and
    // resampled, which does not commute with box filtering exactly: as Transform's, the filter's
    // interpolation error at half resolution, most at the drawings' steep rims (measured 0.024,
    // mean 0.0002).
    EXPECT_LT(compare(*half, full).maxAbs, 0.04);
    EXPECT_LT(compare(*half, full).meanAbs, 0.001);
}

TEST(Multiplane, ALayerAtOrBehindTheCameraIsAnError)
{
    NodeHarness n("Multiplane");
    n.input("layer4", blob()).set("camera_distance", 100.0).set("distance_4", -100.0);
    EXPECT_NE(errorMessage([&] { (void)n.evaluate(); }).find("layer4 is at or behind the camera"), std::string::npos);
}
