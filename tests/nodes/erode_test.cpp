// Erode is Dilate with the sign of `size` turned (nodes/dilate.cpp): the same pixels, its own
// type name and hash.
#include "oiio_image.h"

#include "graph/testing.h"

#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

using namespace kage;
using namespace kage::testing;

namespace {

Image rectangle(Box2i box) { return filled(48, 40, box, 0.5f, 0.25f, 1, 1); }

} // namespace

TEST(Erode, SizeZeroPassesTheInputThrough)
{
    NodeHarness n("Erode");
    n.input("in", rectangle({10, 8, 36, 30})).set("size", 0.0);
    EXPECT_EQ(n.hash(), n.inputHash("in"));
    EXPECT_EQ(n.computeCount(), 0);
}

TEST(Erode, ErodingARectangleIsOpenImageIOsBoxErode)
{
    // The inner parallel set of a rectangle is a rectangle: the Euclidean and the box erode agree.
    const Image in = rectangle({10, 8, 36, 30});
    NodeHarness n("Erode");
    n.input("in", in).set("size", 2.0);
    const OIIO::ImageBuf expected = OIIO::ImageBufAlgo::erode(toImageBuf(in.windowed(in.frame())), 5, 5);
    EXPECT_LT(compare(*n.evaluate(), fromImageBuf(expected)).maxAbs, 1e-6);
    EXPECT_EQ(n.evaluate()->dataWindow(), (Box2i{10, 8, 36, 30}));
}

TEST(Erode, IsDilateWithTheSignTurned)
{
    for (const double size : {-3.5, -1.0, 1.25, 4.0})
        for (const char* channels : {"alpha", "rgba"}) {
            NodeHarness erode("Erode"), dilate("Dilate");
            erode.input("in", rectangle({12, 9, 30, 27})).set("size", size).set("channels", std::string(channels));
            dilate.input("in", rectangle({12, 9, 30, 27})).set("size", -size).set("channels", std::string(channels));
            const ImagePtr e = erode.evaluate(), d = dilate.evaluate();
            EXPECT_EQ(e->dataWindow(), d->dataWindow()) << size << " " << channels;
            EXPECT_EQ(compare(*e, *d).maxAbs, 0.0) << size << " " << channels;
        }
}

TEST(Erode, TheHashFollowsTheSizeAndIsNotDilates)
{
    NodeHarness a("Erode"), b("Erode"), d("Dilate");
    a.input("in", rectangle({12, 9, 30, 27})).set("size", 2.0);
    b.input("in", rectangle({12, 9, 30, 27})).set("size", 2.5);
    d.input("in", rectangle({12, 9, 30, 27})).set("size", -2.0);
    EXPECT_NE(a.hash(), b.hash());
    EXPECT_NE(a.hash(), d.hash());  // the same pixels, but another node: a graph says which it means
}

TEST(Erode, SizeIsInPixelsUnderAProxy)
{
    // At proxy 1/2 the edge moves half as many proxy pixels: a rectangle on even pixels, eroded by
    // an even size, is exactly the full result box-filtered.
    NodeHarness n("Erode");
    n.input("in", rectangle({8, 8, 40, 32})).set("size", 4.0);
    const ImagePtr full = n.evaluate();
    EXPECT_EQ(full->at(11, 20, 3), 0.0f);
    EXPECT_EQ(full->at(12, 20, 3), 1.0f);
    const ImagePtr half = n.proxy(2).evaluate();
    EXPECT_EQ(compare(*half, downsample(*full, 2)).maxAbs, 0.0);
}
