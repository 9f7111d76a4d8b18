#include <gtest/gtest.h>

#include "core/random.hpp"
#include "core/vec2.hpp"

using namespace hfdem;

TEST(Vec2, PerpIsCounterClockwiseRotation) {
    const Vec2 n{1.0, 0.0};
    EXPECT_EQ(perp(n), (Vec2{0.0, 1.0}));
    EXPECT_DOUBLE_EQ(cross(n, perp(n)), 1.0);
}

TEST(Random, SameSeedSameSequenceAndUnitInterval) {
    Random a(42), b(42), c(43);
    bool differs = false;
    for (int k = 0; k < 1000; ++k) {
        const double x = a.uniform();
        EXPECT_EQ(x, b.uniform());
        EXPECT_GE(x, 0.0);
        EXPECT_LT(x, 1.0);
        differs |= (x != c.uniform());
    }
    EXPECT_TRUE(differs);
}
