// The affine resampler's fast path: a map without rotation or shear is filtered along rows and
// then columns (nodes/resample.cpp). It must give what the general path, which weighs every tap
// of every pixel, gives for the same map.
#include "nodes/resample.h"

#include <gtest/gtest.h>

#include <cmath>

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
