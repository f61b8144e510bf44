// Regions of interest, for every node type: a node asked for part of its output computes that
// part exactly as it is in the whole picture, a result kept for a larger region serves a
// smaller one, and one kept for a region a pan moved from serves the part they share. The table below must name every built-in type that computes an image, so a new
// node type is checked here from the day it is added.
#include "core/image_io.h"
#include "graph/registry.h"
#include "graph/testing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

using namespace kage;
using namespace kage::testing;

namespace {

constexpr int W = 64, H = 48;

// A soft-edged drawing with varying colour, and an opaque gradient plate: enough structure that a
// wrong offset, a missing border or a clipped reach shows.
Image drawing(double cx, double cy)
{
    Image img(Box2i{0, 0, W, H}, Box2i{8, 4, 56, 44});
    for (int y = 4; y < 44; ++y)
        for (int x = 8; x < 56; ++x) {
            const double d = std::hypot((x + 0.5 - cx) / 18.0, (y + 0.5 - cy) / 16.0);
            const float a = float(std::clamp((1.0 - d) * 4.0, 0.0, 1.0));
            float* p = img.pixel(x, y);
            p[0] = a * float(x) / W, p[1] = a * float(y) / H, p[2] = a * 0.5f, p[3] = a;
        }
    return img;
}

Image plate()
{
    Image img(Box2i{0, 0, W, H}, Box2i{0, 0, W, H});
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float* p = img.pixel(x, y);
            p[0] = 0.2f + 0.6f * float(x) / W, p[1] = 0.3f, p[2] = 0.2f + 0.5f * float(y) / H, p[3] = 1;
        }
    return img;
}

// How each type is set up for the check: parameters away from their pass-through values, and
// which inputs get the drawing (the others, when fed, get the plate).
struct Setup {
    std::map<std::string, std::string> params;
    std::set<std::string> drawingInputs;
    double tolerance = 0;  // 0: identical to the bit
    bool passes = false;   // hands an input on (at another frame, say): nothing to compute
};

const std::map<std::string, Setup>& setups()
{
    static const std::map<std::string, Setup> s = {
        {"AlphaSimplify", {{{"sigma", "2.5"}, {"threshold", "0.4"}}, {"in"}}},
        {"CDL", {{{"slope", "[1.2, 0.9, 1]"}, {"offset", "[0.02, 0, 0]"}, {"power", "[1.1, 1, 0.9]"}, {"saturation", "0.8"}}, {"in"}}},
        {"Clamp", {{{"maximum", "0.3"}}, {"in"}}},
        {"ColorSpace", {{{"out_colorspace", "sRGB"}}, {"in"}}},
        {"FrameHold", {{{"frame", "3"}}, {"in"}, 0, true}},
        {"FrameRange", {{{"first", "1"}, {"last", "5"}}, {"in"}, 0, true}},
        {"Grade", {{{"gain", "[1.5, 1, 0.5]"}, {"lift", "[0.1, 0, 0]"}, {"gamma", "[1.2, 1, 1]"}, {"unpremultiply", "false"}}, {"in"}}},
        {"Invert", {{{"channels", "rgba"}}, {"in"}}},
        {"Premultiply", {{}, {"in"}}},
        {"Ramp", {{{"type", "radial"}, {"center", "[30, 20]"}, {"radius", "25"}, {"width", "64"}, {"height", "48"}, {"alpha1", "0"}}, {}}},
        {"Retime", {{{"speed", "0.5"}, {"start", "0"}, {"filter", "blend"}}, {"in"}}},
        {"Saturation", {{{"saturation", "0.3"}}, {"in"}}},
        {"Shape", {{{"type", "ellipse"}, {"center", "[30, 22]"}, {"size", "[30, 20]"}, {"softness", "4"}, {"width", "64"}, {"height", "48"}}, {}}},
        {"Switch", {{{"which", "1"}}, {"in0", "in1"}, 0, true}},
        {"TimeOffset", {{{"offset", "2"}}, {"in"}, 0, true}},
        {"Unpremultiply", {{}, {"in"}}},
        {"Blur", {{{"sigma", "3"}}, {"in"}}},
        {"Checker", {{{"size", "5"}, {"width", "64"}, {"height", "48"}}, {}}},
        {"Composite", {{{"operation", "over"}}, {"A"}}},
        {"Constant", {{{"width", "64"}, {"height", "48"}, {"color", "[0.2, 0.4, 0.6]"}}, {}}},
        {"Crop", {{{"box_min", "[6, 5]"}, {"box_max", "[50, 40]"}, {"softness", "3"}, {"reformat", "true"}}, {"in"}}},
        {"DepthComposite", {{}, {"character", "other"}}},
        {"BoundaryLine", {{{"width", "3"}, {"placement", "centered"}, {"where", "contact"}, {"contact_distance", "5"}, {"color", "[1, 0.5, 0]"}}, {"in", "character"}}},
        {"Dilate", {{{"size", "3.5"}}, {"in"}}},
        {"Erode", {{{"size", "2.5"}}, {"in"}}},
        {"EdgeBlur", {{{"size", "2"}, {"edge_width", "3"}, {"falloff", "2"}}, {"in"}}},
        {"Lattice", {{{"point_0_3", "[6, -4]"}, {"point_2_1", "[-3, 2]"}, {"margin", "3"}}, {"in"}}},
        {"LocalBlur", {{{"sigma", "3"}, {"region1", "true"}, {"region1_center", "[30, 22]"}, {"region1_radius", "[10, 8]"}, {"region1_falloff", "5"}, {"region2", "true"}, {"region2_shape", "polygon"}, {"region2_points", "40,4 60,10 50,30"}, {"region2_sigma", "1"}}, {"in"}}},
        {"Merge", {{{"operation", "atop"}, {"mix", "0.8"}}, {"A", "mask"}}},
        {"Multiplane", {{{"pan", "[5.5, -3]"}, {"zoom", "1.1"}, {"camera_distance", "300"}, {"distance_1", "150"}, {"width", "64"}, {"height", "48"}, {"filter", "lanczos3"}}, {"layer0", "layer1"}}},
        {"Reformat", {{{"format", "custom"}, {"width", "40"}, {"height", "36"}, {"resize", "fit"}, {"filter", "lanczos3"}}, {"in"}}},
        {"Shuffle", {{{"red", "alpha"}, {"alpha", "one"}}, {"in"}}},
        {"Tint", {{{"color", "[0.5, 1, 2]"}, {"opacity", "0.7"}}, {"in"}}},
        {"Transform", {{{"rotate", "15"}, {"scale", "0.9"}, {"filter", "lanczos3"}}, {"in"}}},
        {"ShadowMapProject", {{{"map_resolution", "128"}, {"light_azimuth", "30"}, {"light_elevation", "40"}}, {"occluder"}}},
    };
    return s;
}

// Types checked elsewhere: Read decodes files (read_test holds the same checks for each format it
// reads regions of, and for PNG, which it decodes whole) and Write has no image output.
const std::set<std::string> elsewhere = {"Read", "Write"};

void feed(NodeHarness& n, const NodeType& type, const Setup& setup)
{
    for (const PortSpec& p : type.inputs()) {
        if (p.type != imagePort) continue;
        if (setup.drawingInputs.count(p.name)) n.input(p.name, drawing(30 + 4.0 * double(p.name.size()), 26));
        else if (!p.optional) n.input(p.name, plate());
    }
    for (const auto& [param, value] : setup.params) n.set(param, value);
}

// The regions asked for: inside the drawing, across its edge, past the frame's corner, a thin
// strip, and one wholly outside.
const std::vector<Box2i> regions = {{20, 14, 36, 30}, {2, 2, 21, 17}, {50, 36, 72, 56}, {0, 23, 64, 24}, {-30, -20, -10, -5}};

} // namespace

TEST(Regions, EveryImageNodeTypeIsCoveredHere)
{
    for (const NodeType* t : Registry::global().all()) {
        if (elsewhere.count(t->name())) continue;
        EXPECT_TRUE(setups().count(t->name())) << t->name() << ": add it to the region test's table";
    }
}

TEST(Regions, APartOfTheOutputIsTheSameAsInTheWholePicture)
{
    for (const auto& [name, setup] : setups()) {
        const NodeType* type = Registry::global().find(name);
        ASSERT_NE(type, nullptr) << name;
        NodeHarness whole(name);
        feed(whole, *type, setup);
        const ImagePtr all = whole.evaluate(1, 32);  // the frame and more: every region lies in it
        if (setup.passes) EXPECT_EQ(whole.computeCount(), 0) << name;
        else ASSERT_NE(whole.computeCount(), 0) << name << " passes through: set it up to compute";
        for (const Box2i& r : regions) {
            NodeHarness part(name);  // a cache of its own: the part is computed, not served
            feed(part, *type, setup);
            const ImagePtr img = part.evaluateRegion(r);
            EXPECT_EQ(img->frame(), all->frame()) << name;
            double worst = 0;
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x)
                    for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(img->at(x, y, c) - all->at(x, y, c))));
            EXPECT_LE(worst, setup.tolerance) << name << " over [" << r.x0 << ", " << r.y0 << ", " << r.x1 << ", " << r.y1 << ")";
            // No more than the region asked for is computed: the data window keeps to it (a
            // pass-through hands on its input's result, which may hold more).
            if (!setup.passes) {
                EXPECT_TRUE(r.contains(img->dataWindow())) << name;
            }
        }
    }
}

TEST(Regions, AResultKeptForALargerRegionServesASmallerOne)
{
    for (const auto& [name, setup] : setups()) {
        if (setup.passes) continue;  // the input's results are the node's
        NodeHarness n(name);
        feed(n, *Registry::global().find(name), setup);
        (void)n.evaluate();
        const int computed = n.computeCount();
        (void)n.evaluateRegion({10, 10, 30, 30});
        EXPECT_EQ(n.computeCount(), computed) << name << ": the frame's result covers the region";
        (void)n.evaluate(1, 8);
        EXPECT_EQ(n.computeCount(), computed + 1) << name << ": a larger region is computed";
    }
}

// A pan: the region moves by a few pixels, and what the result kept for the region before covers
// of it is reused, the rest computed beside it (Evaluator::pull): the image is the same as in the
// whole picture, to the bit as a part of it is, and takes one compute.
TEST(Regions, AResultForARegionAPanMovedFromServesThePartTheyShare)
{
    const Box2i before{4, 2, 44, 36}, after{9, 6, 49, 40};
    for (const auto& [name, setup] : setups()) {
        if (setup.passes) continue;
        NodeHarness whole(name), panned(name);
        feed(whole, *Registry::global().find(name), setup);
        feed(panned, *Registry::global().find(name), setup);
        const ImagePtr all = whole.evaluate(1, 32);
        (void)panned.evaluateRegion(before);
        const int computed = panned.computeCount();
        const ImagePtr img = panned.evaluateRegion(after);
        EXPECT_LE(panned.computeCount(), 2 * computed) << name << ": each node once more, at most";
        double worst = 0;
        for (int y = after.y0; y < after.y1; ++y)
            for (int x = after.x0; x < after.x1; ++x)
                for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(img->at(x, y, c) - all->at(x, y, c))));
        EXPECT_LE(worst, setup.tolerance) << name;
        EXPECT_TRUE(after.contains(img->dataWindow())) << name;
    }
}
