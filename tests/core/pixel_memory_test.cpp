// The pixel pool (core/pixel_memory.h): a freed large block serves the next one of about its size,
// the pool keeps no more than its limit, and small blocks and sanitizer builds bypass it.
#include "core/image.h"

#include <gtest/gtest.h>

#include <cstring>

using namespace kage;
namespace pm = kage::pixel_memory;

namespace {

#if defined(KAGE_SANITIZE) || defined(KAGE_SANITIZE_THREAD)
constexpr bool pooled = false;
#else
constexpr bool pooled = true;
#endif

constexpr size_t mib = size_t(1) << 20;

} // namespace

TEST(PixelMemoryTest, AFreedLayerBlockServesTheNextLayerOfAboutItsSize)
{
    pm::trim();
    const Box2i frame{0, 0, 1920, 1080};
    const pm::Stats s0 = pm::stats();
    const float* first = nullptr;
    {
        Image a(frame, frame);
        first = a.data();
        a.pixel(1919, 1079)[3] = 1.0f;
    }
    const pm::Stats s1 = pm::stats();
    // A slightly smaller window (a shadow that moved) rounds to the same block.
    Image b(frame, Box2i{0, 0, 1920, 1070});
    const pm::Stats s2 = pm::stats();
    if (pooled) {
        EXPECT_EQ(s1.mapped - s0.mapped, 1u);
        EXPECT_GE(s1.pooledBytes, 1920u * 1080 * 16);
        EXPECT_EQ(s2.reused - s1.reused, 1u);
        EXPECT_EQ(b.data(), first);
        EXPECT_EQ(s2.pooledBytes, s0.pooledBytes);
    } else {
        EXPECT_EQ(s2.mapped, s0.mapped);
        EXPECT_EQ(s2.reused, s0.reused);
    }
    // A reused block is zero-filled like a fresh one when the image asks for zeros.
    EXPECT_EQ(b.pixel(1919, 1069)[3], 0.0f);
    EXPECT_EQ(b.pixel(0, 0)[0], 0.0f);
}

TEST(PixelMemoryTest, ABlockMuchLargerThanTheRequestIsNotHandedOut)
{
    pm::trim();
    void* big = pm::allocate(64 * mib);
    pm::deallocate(big, 64 * mib);
    const pm::Stats s0 = pm::stats();
    void* small = pm::allocate(8 * mib);  // would waste 56 MiB of the pooled block
    EXPECT_NE(small, big);
    EXPECT_EQ(pm::stats().reused, s0.reused);
    pm::deallocate(small, 8 * mib);
    pm::trim();
}

TEST(PixelMemoryTest, ThePoolKeepsNoMoreThanItsLimit)
{
    pm::trim();
    const size_t limit = pm::poolLimit();
    pm::setPoolLimit(10 * mib);
    void* blocks[4];
    for (void*& b : blocks) b = pm::allocate(4 * mib);
    const pm::Stats inUse = pm::stats();
    for (void* b : blocks) pm::deallocate(b, 4 * mib);
    const pm::Stats s = pm::stats();
    EXPECT_LE(s.pooledBytes, 10 * mib);
    if (pooled) {
        EXPECT_EQ(s.pooledBytes, 8 * mib);  // two of the four
        EXPECT_EQ(inUse.mappedBytes - s.mappedBytes, 8 * mib);  // the other two went back
    }
    pm::setPoolLimit(4 * mib);
    EXPECT_LE(pm::stats().pooledBytes, 4 * mib);
    pm::trim();
    EXPECT_EQ(pm::stats().pooledBytes, 0u);
    pm::setPoolLimit(limit);
}

TEST(PixelMemoryTest, SmallBlocksAreNotPooled)
{
    pm::trim();
    const pm::Stats s0 = pm::stats();
    for (int i = 0; i < 3; ++i) {
        Image img(Box2i{0, 0, 64, 64}, Box2i{0, 0, 64, 64});
        img.pixel(63, 63)[0] = 1.0f;
    }
    const pm::Stats s1 = pm::stats();
    EXPECT_EQ(s1.mapped, s0.mapped);
    EXPECT_EQ(s1.reused, s0.reused);
    EXPECT_EQ(s1.pooledBytes, 0u);
}

TEST(PixelMemoryTest, ZeroBytesGiveAUsablePointer)
{
    void* p = pm::allocate(0);
    EXPECT_NE(p, nullptr);
    pm::deallocate(p, 0);
}

TEST(PixelMemoryTest, OverItsLimitThePoolGivesBackTheBlocksPooledLongestAgo)
{
    if (!pooled) return;  // nothing is pooled under the sanitizers (the other tests check that)
    pm::trim();
    const size_t limit = pm::poolLimit();
    pm::setPoolLimit(12 * mib);
    // Three small blocks fill the pool; a larger one freed after them must be kept, and the
    // oldest small ones go.
    void* small[3];
    for (void*& b : small) b = pm::allocate(4 * mib);
    void* large = pm::allocate(8 * mib);
    for (void* b : small) pm::deallocate(b, 4 * mib);
    pm::deallocate(large, 8 * mib);
    EXPECT_EQ(pm::stats().pooledBytes, 12 * mib);  // the large one and the newest small one
    const pm::Stats s0 = pm::stats();
    void* again = pm::allocate(8 * mib);
    EXPECT_EQ(again, large);
    EXPECT_EQ(pm::stats().reused, s0.reused + 1);
    pm::deallocate(again, 8 * mib);
    pm::trim();
    pm::setPoolLimit(limit);
}

TEST(PixelMemoryTest, ALargerBlockHandedOutComesBackWholeWhenFreed)
{
    if (!pooled) return;  // nothing is pooled under the sanitizers (the other tests check that)
    pm::trim();
    void* big = pm::allocate(16 * mib);
    pm::deallocate(big, 16 * mib);
    const pm::Stats s0 = pm::stats();
    // 14 MiB fits the 16 MiB block (a waste under a quarter); freed, all 16 MiB are pooled again.
    void* p = pm::allocate(14 * mib);
    EXPECT_EQ(p, big);
    pm::deallocate(p, 14 * mib);
    const pm::Stats s1 = pm::stats();
    EXPECT_EQ(s1.pooledBytes, 16 * mib);
    EXPECT_EQ(s1.mappedBytes, s0.mappedBytes);
    pm::trim();
    EXPECT_EQ(pm::stats().mappedBytes, s0.mappedBytes - 16 * mib) << "trim gives the whole mapping back";
}

// What is in use, and its peak, counted for every block, large or small, pooled or not (a batch
// render measures a frame's pixels with them, under the sanitizers too).
TEST(PixelMemoryTest, CountsThePixelsInUseAndTheirPeak)
{
    const size_t before = pm::inUseBytes();
    pm::resetPeakInUse();
    EXPECT_EQ(pm::peakInUseBytes(), before);
    const size_t large = 3 * mib + 5, small = 1000;
    void* a = pm::allocate(large);
    void* b = pm::allocate(small);
    EXPECT_EQ(pm::inUseBytes(), before + large + small);
    pm::deallocate(a, large);
    EXPECT_EQ(pm::inUseBytes(), before + small);
    void* c = pm::allocate(small);
    EXPECT_EQ(pm::peakInUseBytes(), before + large + small);  // the most at once, not the last
    pm::deallocate(b, small);
    pm::deallocate(c, small);
    EXPECT_EQ(pm::inUseBytes(), before);
    pm::resetPeakInUse();
    EXPECT_EQ(pm::peakInUseBytes(), before);
}
