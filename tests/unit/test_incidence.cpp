// The per-particle incidence table of the force gather (src/mechanics/incidence.hpp):
// each particle's interactions, those where it is j first, then those where it is i,
// each part in increasing interaction order, whatever order the pairs come in.

#include "mechanics/incidence.hpp"

#include <cstdint>
#include <gtest/gtest.h>
#include <vector>

using namespace hfdem;

namespace {

struct Pair {
    std::size_t i;
    std::size_t j;
};

std::vector<std::int32_t> part(const Incidence& t, std::size_t p, bool as_j) {
    const std::int32_t begin = as_j ? t.offsets[p] : t.split[p];
    const std::int32_t end = as_j ? t.split[p] : t.offsets[p + 1];
    return {t.entries.begin() + begin, t.entries.begin() + end};
}

} // namespace

TEST(Incidence, EachParticleListsItsInteractionsAsJThenAsI) {
    // Pairs in no particular order, some with i > j, a particle with none (4).
    const std::vector<Pair> pairs = {{0, 1}, {2, 1}, {1, 3}, {0, 2}, {3, 0}, {2, 3}};
    Incidence t;
    t.build(5, pairs);
    ASSERT_EQ(t.offsets.size(), 6u);
    ASSERT_EQ(t.split.size(), 5u);
    EXPECT_EQ(t.entries.size(), 2 * pairs.size());
    using V = std::vector<std::int32_t>;
    EXPECT_EQ(part(t, 0, true), (V{4}));
    EXPECT_EQ(part(t, 0, false), (V{0, 3}));
    EXPECT_EQ(part(t, 1, true), (V{0, 1}));
    EXPECT_EQ(part(t, 1, false), (V{2}));
    EXPECT_EQ(part(t, 2, true), (V{3}));
    EXPECT_EQ(part(t, 2, false), (V{1, 5}));
    EXPECT_EQ(part(t, 3, true), (V{2, 5}));
    EXPECT_EQ(part(t, 3, false), (V{4}));
    EXPECT_TRUE(part(t, 4, true).empty());
    EXPECT_TRUE(part(t, 4, false).empty());

    // Rebuilt with fewer pairs on the same storage: no stale entries.
    t.build(5, std::vector<Pair>{{3, 4}});
    EXPECT_EQ(t.entries.size(), 2u);
    EXPECT_EQ(part(t, 4, true), (V{0}));
    EXPECT_EQ(part(t, 3, false), (V{0}));
    EXPECT_TRUE(part(t, 0, true).empty());
    EXPECT_TRUE(part(t, 0, false).empty());
}
