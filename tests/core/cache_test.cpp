#include "core/cache.h"

#include <gtest/gtest.h>

#include <map>

using namespace kage;

namespace {
Hash key(int i) { return Hasher().append(i).finish(); }
std::shared_ptr<const void> value(int i) { return std::make_shared<const int>(i); }
} // namespace

TEST(Cache, FindsWhatWasInserted)
{
    Cache c(1000);
    c.insert(key(1), value(1), 100);
    auto v = c.find(key(1));
    ASSERT_TRUE(v);
    EXPECT_EQ(*std::static_pointer_cast<const int>(v), 1);
    EXPECT_FALSE(c.find(key(2)));
    EXPECT_EQ(c.stats().hits, 1u);
    EXPECT_EQ(c.stats().misses, 1u);
}

TEST(Cache, NeverHoldsMoreThanItsBudget)
{
    Cache c(1000);
    for (int i = 0; i < 100; ++i) {
        c.insert(key(i), value(i), 300);
        EXPECT_LE(c.bytes(), 1000u);
    }
    EXPECT_EQ(c.entries(), 3u);
    EXPECT_LE(c.stats().peakBytes, 1000u);
}

TEST(Cache, EvictsTheLeastRecentlyUsed)
{
    Cache c(1000);
    c.insert(key(1), value(1), 400);
    c.insert(key(2), value(2), 400);
    ASSERT_TRUE(c.find(key(1)));  // 1 is now more recent than 2
    c.insert(key(3), value(3), 400);
    EXPECT_TRUE(c.find(key(1)));
    EXPECT_FALSE(c.find(key(2)));
    EXPECT_TRUE(c.find(key(3)));
}

TEST(Cache, KeepsNothingLargerThanTheBudget)
{
    Cache c(100);
    c.insert(key(1), value(1), 101);
    EXPECT_FALSE(c.find(key(1)));
    EXPECT_EQ(c.bytes(), 0u);
}

TEST(Cache, ShrinkingTheBudgetEvicts)
{
    Cache c(1000);
    for (int i = 0; i < 3; ++i) c.insert(key(i), value(i), 300);
    c.setBudget(400);
    EXPECT_LE(c.bytes(), 400u);
    EXPECT_EQ(c.entries(), 1u);
    EXPECT_TRUE(c.find(key(2)));
}

TEST(Cache, ReinsertingAKeyReplacesIt)
{
    Cache c(1000);
    c.insert(key(1), value(1), 300);
    c.insert(key(1), value(7), 500);
    EXPECT_EQ(c.bytes(), 500u);
    EXPECT_EQ(*std::static_pointer_cast<const int>(c.find(key(1))), 7);
}

TEST(Cache, EntriesRememberTheGenerationTheyWereLastUsedIn)
{
    Cache c(1000);
    EXPECT_EQ(c.nextGeneration(), 1u);
    c.insert(key(1), value(1), 100);
    c.insert(key(2), value(2), 100);
    EXPECT_EQ(c.nextGeneration(), 2u);
    ASSERT_TRUE(c.find(key(1)));  // 1 used again in generation 2, 2 not
    c.insert(key(3), value(3), 100);
    std::map<int, uint64_t> seen;
    c.evictIf([&](const Hash& k, uint64_t used) {
        for (int i = 1; i <= 3; ++i)
            if (k == key(i)) seen[i] = used;
        return used < 2;
    });
    EXPECT_EQ(seen, (std::map<int, uint64_t>{{1, 2}, {2, 1}, {3, 2}}));
    EXPECT_TRUE(c.find(key(1)));
    EXPECT_FALSE(c.find(key(2)));
    EXPECT_TRUE(c.find(key(3)));
    EXPECT_EQ(c.bytes(), 200u);
    EXPECT_EQ(c.entries(), 2u);
    EXPECT_EQ(c.stats().evictions, 1u);
}

// A pan's region: no result contains it, and the one overlapping it most is found (with its
// region), not one that touches it less or one of another key.
TEST(Cache, FindsTheResultOverlappingARegionMost)
{
    Cache c(1000);
    c.insert(key(1), Box2i{0, 0, 100, 100}, value(1), 10);
    c.insert(key(1), Box2i{60, 0, 160, 100}, value(2), 10);
    c.insert(key(2), Box2i{80, 0, 180, 100}, value(3), 10);
    const Box2i moved{90, 0, 190, 100};
    EXPECT_FALSE(c.find(key(1), moved));
    const Cache::Part p = c.findOverlapping(key(1), moved);
    ASSERT_TRUE(p.value);
    EXPECT_EQ(*std::static_pointer_cast<const int>(p.value), 2);
    EXPECT_EQ(p.region, (Box2i{60, 0, 160, 100}));
    EXPECT_FALSE(c.findOverlapping(key(1), Box2i{200, 0, 300, 100}).value);
    EXPECT_FALSE(c.findOverlapping(key(3), moved).value);
}

// findIfKept counts a hit as find does but not a miss, and a result it finds becomes the most
// recent, as with find.
TEST(Cache, FindIfKeptCountsAHitButNoMiss)
{
    Cache c(1000);
    c.insert(key(1), Box2i{0, 0, 100, 100}, value(1), 400);
    c.insert(key(2), value(2), 400);
    EXPECT_FALSE(c.findIfKept(key(1), Box2i{0, 0, 101, 100}));
    EXPECT_FALSE(c.findIfKept(key(3), Box2i::everything()));
    EXPECT_EQ(c.stats().misses, 0u);
    EXPECT_EQ(c.stats().hits, 0u);
    const auto v = c.findIfKept(key(1), Box2i{10, 10, 50, 50});
    ASSERT_TRUE(v);
    EXPECT_EQ(*std::static_pointer_cast<const int>(v), 1);
    EXPECT_EQ(c.stats().hits, 1u);
    EXPECT_EQ(c.stats().misses, 0u);
    c.insert(key(3), value(3), 400);  // 2 is now the least recent
    EXPECT_TRUE(c.find(key(1), Box2i{0, 0, 100, 100}));
    EXPECT_FALSE(c.find(key(2)));
}

// refresh makes each key's entry used last the most recent, whatever was used after it, and
// counts nothing; a key's other regions, and keys it is not given, age as before.
TEST(Cache, RefreshMakesEachKeysEntryUsedLastTheMostRecent)
{
    Cache c(1000);
    c.insert(key(1), Box2i{0, 0, 100, 100}, value(1), 200);    // a pan's old region of a plate
    c.insert(key(1), Box2i{50, 0, 150, 100}, value(2), 200);   // and the region it is at now
    c.insert(key(2), value(3), 200);                            // a plate read whole
    c.insert(key(3), value(4), 200);                            // a Crop of it, served again and again
    c.insert(key(4), value(5), 200);
    EXPECT_TRUE(c.find(key(3)));
    const Cache::Stats before = c.stats();
    c.refresh({key(1), key(2), key(9)});
    EXPECT_EQ(c.stats().hits, before.hits);
    EXPECT_EQ(c.stats().misses, before.misses);
    // Least recent first now: key 1's old region, 4, 3, then 1's region now and 2.
    c.insert(key(5), value(6), 200);
    EXPECT_FALSE(c.findIfKept(key(1), Box2i{0, 0, 100, 100}));
    c.insert(key(6), value(7), 200);
    EXPECT_FALSE(c.findIfKept(key(4), Box2i::everything()));
    EXPECT_TRUE(c.findIfKept(key(1), Box2i{50, 0, 150, 100}));
    EXPECT_TRUE(c.findIfKept(key(2), Box2i::everything()));
    EXPECT_TRUE(c.findIfKept(key(3), Box2i::everything()));
}
