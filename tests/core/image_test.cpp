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
