// The affine resampler's fast path: a map without rotation or shear is filtered along columns and
// then rows (nodes/resample.cpp). It must give what the general path, which weighs every tap of
// every pixel, gives for the same map, and a column pass kept for a move along x must give, moved,
// what the pass made afresh gives.
#include "nodes/resample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

using namespace kage;

namespace {

// A plate with structure at every scale, its data window off the frame's corner.
Image plate()
{
    Image img(Box2i{0, 0, 80, 60}, Box2i{-5, 3, 70, 60});
    for (int y = 3; y < 60; ++y)
        for (int x = -5; x < 70; ++x) {
            float* p = img.pixel(x, y);
            p[0] = float(0.5 + 0.5 * std::sin(x * 0.7 + y * 0.1)), p[1] = float((x * 7 + y * 13) % 17) / 17.0f, p[2] = float(y) / 60, p[3] = 1;
        }
    return img;
}

} // namespace

TEST(ResampleAffine, AScaleAndMoveGivesWhatTheGeneralPathGives)
{
    const Image in = plate();
    for (const Filter f : {Filter::Bilinear, Filter::Cubic, Filter::Lanczos3})
        for (const double s : {0.37, 0.8, 1.0, 1.7}) {
            const Affine m{s, 0, 3.3, 0, s * 1.1, -2.6};
            // A shear far too small to move any point (1e-300 of a pixel) takes the general path
            // with the same taps and weights.
            Affine general = m;
            general.b = 1e-300;
            const Box2i frame{0, 0, 90, 70}, region{-4, 2, 85, 66};
            const Image fast = resampleAffine(in, m, f, frame, region), slow = resampleAffine(in, general, f, frame, region);
            ASSERT_EQ(fast.dataWindow(), slow.dataWindow()) << int(f) << " " << s;
            ASSERT_FALSE(fast.dataWindow().empty());
            double worst = 0;
            for (int y = fast.dataWindow().y0; y < fast.dataWindow().y1; ++y)
                for (int x = fast.dataWindow().x0; x < fast.dataWindow().x1; ++x)
                    for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(fast.pixel(x, y)[c] - slow.pixel(x, y)[c])));
            // Float rounding only: the general path sums in double, this one in float.
            EXPECT_LT(worst, 2e-6) << "filter " << int(f) << " scale " << s;
        }
}

namespace {

bool samePixels(const Image& a, const Image& b)
{
    if (a.dataWindow() != b.dataWindow() || a.frame() != b.frame()) return false;
    for (int y = a.dataWindow().y0; y < a.dataWindow().y1; ++y)
        if (std::memcmp(a.row(y), b.row(y), a.rowFloats() * sizeof(float)) != 0) return false;
    return true;
}

} // namespace

// A pan moves a layer along x: the pass along columns is the same at every step and is made once;
// the pixels are those the resampler gives without keeping anything, bit for bit. A move along y,
// or another scale, makes another.
TEST(ResampleAffine, AMoveAlongXFiltersAlongRowsAloneWithTheColumnPassKept)
{
    const Image in = plate();
    std::map<Hash, std::shared_ptr<const Image>> kept;
    int made = 0;
    const KeptPass keep{[&](const Hash& key, const std::function<Image()>& make) {
                            auto& slot = kept[key];
                            if (!slot) slot = std::make_shared<const Image>(make()), ++made;
                            return slot;
                        },
                        Box2i::everything()};
    const Box2i frame{0, 0, 90, 70}, region{-4, 2, 85, 66};
    for (const Filter f : {Filter::Bilinear, Filter::Cubic, Filter::Lanczos3}) {
        kept.clear(), made = 0;
        for (const double x : {3.3, 5.8, -7.25, 11.0}) {
            const Affine m{0.77, 0, x, 0, 0.77, -2.6};
            const Image fresh = resampleAffine(in, m, f, frame, region), reused = resampleAffine(in, m, f, frame, region, &keep);
            ASSERT_FALSE(fresh.dataWindow().empty());
            EXPECT_TRUE(samePixels(fresh, reused)) << "filter " << int(f) << " x " << x;
        }
        EXPECT_EQ(made, 1) << "filter " << int(f);
        (void)resampleAffine(in, Affine{0.77, 0, 3.3, 0, 0.77, 1.4}, f, frame, region, &keep);
        EXPECT_EQ(made, 2) << "a move along y";
        (void)resampleAffine(in, Affine{0.77, 0, 3.3, 0, 0.9, -2.6}, f, frame, region, &keep);
        EXPECT_EQ(made, 3) << "another scale along y";
        // Not kept (the keeper returns null): the pass is made for the call alone, and the pixels
        // are the same.
        const KeptPass none{[&](const Hash&, const std::function<Image()>&) { return std::shared_ptr<const Image>(); }, Box2i::everything()};
        const Affine m{0.77, 0, 4.1, 0, 0.77, -2.6};
        EXPECT_TRUE(samePixels(resampleAffine(in, m, f, frame, region, &none), resampleAffine(in, m, f, frame, region)));
        // A region of other rows is another pass; one of other columns is not.
        (void)resampleAffine(in, Affine{0.77, 0, 3.3, 0, 0.77, -2.6}, f, frame, Box2i{10, 2, 40, 66}, &keep);
        EXPECT_EQ(made, 3) << "other columns";
        (void)resampleAffine(in, Affine{0.77, 0, 3.3, 0, 0.77, -2.6}, f, frame, Box2i{-4, 10, 85, 30}, &keep);
        EXPECT_EQ(made, 4) << "other rows";
    }
    // The pass covers the columns the caller asked of the input (`over`, within the input's
    // window: -5 to 70), and never fewer than the call reads (from -5 here), not the whole input.
    Box2i passWindow;
    const KeptPass narrow{[&](const Hash&, const std::function<Image()>& make) {
                              auto pass = std::make_shared<const Image>(make());
                              passWindow = pass->dataWindow();
                              return pass;
                          },
                          Box2i{0, 0, 40, 60}};
    const Affine m{0.77, 0, 3.3, 0, 0.77, -2.6};
    const Box2i left{0, 2, 20, 66};
    EXPECT_TRUE(samePixels(resampleAffine(in, m, Filter::Cubic, frame, left, &narrow), resampleAffine(in, m, Filter::Cubic, frame, left)));
    EXPECT_EQ(passWindow.x0, -5);
    EXPECT_EQ(passWindow.x1, 40);
}
