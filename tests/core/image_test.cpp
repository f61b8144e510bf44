#include "core/image.h"

#include <gtest/gtest.h>

using namespace kage;

TEST(Image, StoresOnlyItsDataWindowAndReadsZeroOutside)
{
    Image img(Box2i{0, 0, 100, 50}, Box2i{10, 5, 20, 15});
    EXPECT_EQ(img.rowFloats(), 40u);
    img.pixel(10, 5)[3] = 1;
    EXPECT_EQ(img.at(10, 5, 3), 1);
    EXPECT_EQ(img.at(0, 0, 3), 0);
    EXPECT_EQ(img.at(25, 5, 3), 0);
}

TEST(Image, WindowedCopiesAndZeroExtends)
{
    Image img(Box2i{0, 0, 10, 10}, Box2i{2, 2, 4, 4});
    img.pixel(3, 3)[0] = 0.25f;
    const Image w = img.windowed(Box2i{0, 0, 10, 10});
    EXPECT_EQ(w.dataWindow(), (Box2i{0, 0, 10, 10}));
    EXPECT_EQ(w.at(3, 3, 0), 0.25f);
    EXPECT_EQ(w.at(0, 0, 0), 0);
    const Image c = img.windowed(Box2i{3, 3, 4, 4});
    EXPECT_EQ(c.at(3, 3, 0), 0.25f);
}

TEST(Image, NonZeroBoundsIsTheTightBox)
{
    Image img(Box2i{0, 0, 10, 10}, Box2i{0, 0, 10, 10});
    EXPECT_TRUE(img.nonZeroBounds().empty());
    img.pixel(2, 7)[1] = 1;
    img.pixel(5, 3)[3] = 1;
    EXPECT_EQ(img.nonZeroBounds(), (Box2i{2, 3, 6, 8}));
}

TEST(Box, IntersectAndUnite)
{
    EXPECT_EQ(intersect(Box2i{0, 0, 10, 10}, Box2i{5, 5, 20, 20}), (Box2i{5, 5, 10, 10}));
    EXPECT_TRUE(intersect(Box2i{0, 0, 1, 1}, Box2i{2, 2, 3, 3}).empty());
    EXPECT_EQ(unite(Box2i{}, Box2i{1, 1, 2, 2}), (Box2i{1, 1, 2, 2}));
    EXPECT_EQ(unite(Box2i{0, 0, 1, 1}, Box2i{2, 2, 3, 3}), (Box2i{0, 0, 3, 3}));
}

// Large images take the parallel row loops (from 32768 pixels): the same answers as small ones.
TEST(Image, LargeImagesAreZeroedCroppedAndMeasuredRowByRowInParallel)
{
    const Box2i frame{0, 0, 640, 480};
    const Box2i window{-8, -4, 650, 490};
    {
        Image dirty(frame, window);  // its block goes back to the pool, to be handed out again
        for (int y = window.y0; y < window.y1; ++y)
            for (int x = window.x0; x < window.x1; ++x) dirty.pixel(x, y)[1] = 7.0f;
    }
    Image img(frame, window);
    for (int y = window.y0; y < window.y1; ++y)
        for (int x = window.x0; x < window.x1; ++x)
            for (int c = 0; c < 4; ++c) ASSERT_EQ(img.pixel(x, y)[c], 0.0f) << x << ", " << y;
    EXPECT_TRUE(img.nonZeroBounds().empty());
    img.pixel(100, 7)[3] = 0.5f;
    img.pixel(-8, 300)[0] = 1.0f;
    img.pixel(400, 489)[2] = -1.0f;
    EXPECT_EQ(img.nonZeroBounds(), (Box2i{-8, 7, 401, 490}));
    img.pixel(649, 200)[1] = 2.0f;
    EXPECT_EQ(img.nonZeroBounds(), (Box2i{-8, 7, 650, 490}));

    const Image cropped = img.windowed({50, 0, 500, 480});  // partly outside on the right, inside on the left
    EXPECT_EQ(cropped.dataWindow(), (Box2i{50, 0, 500, 480}));
    EXPECT_EQ(cropped.at(100, 7, 3), 0.5f);
    EXPECT_EQ(cropped.at(400, 479, 2), 0.0f);  // row 489 is outside the new window
    EXPECT_EQ(cropped.nonZeroBounds(), (Box2i{100, 7, 101, 8}));
    const Image grown = img.windowed({-20, -10, 700, 500});
    for (int y = -10; y < 500; ++y)
        for (int x = -20; x < 700; ++x)
            for (int c = 0; c < 4; ++c) ASSERT_EQ(grown.pixel(x, y)[c], img.at(x, y, c)) << x << ", " << y << ", " << c;
}
