// The update rules of `hfdem calibrate mechanics` (scenarios/calibration_updates.hpp,
// docs/calibration.md) on synthetic response functions whose roots are known by hand.
#include "scenarios/calibration_updates.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <stdexcept>
#include <vector>

namespace {

using hfdem::ResponsePoint;

// The affine 2D lattice value nu = (1 - a) / (3 + a), times c.
double lattice_nu(double alpha, double c) {
    return c * (1.0 - alpha) / (3.0 + alpha);
}

} // namespace

TEST(CalibrationUpdates, RelativeErrorAndTolerance) {
    EXPECT_NEAR(hfdem::relative_error(105.0, 100.0), 0.05, 1e-15);
    EXPECT_NEAR(hfdem::relative_error(90.0, 100.0), -0.1, 1e-15);
    EXPECT_TRUE(hfdem::within_tolerance(104.9, 100.0, 0.05));
    EXPECT_TRUE(hfdem::within_tolerance(95.1, 100.0, 0.05));
    EXPECT_FALSE(hfdem::within_tolerance(105.1, 100.0, 0.05));
    EXPECT_FALSE(hfdem::within_tolerance(94.9, 100.0, 0.05));
    EXPECT_FALSE(hfdem::within_tolerance(std::nan(""), 100.0, 0.05));
}

TEST(CalibrationUpdates, SecantStepIsTheRootOfTheLineThroughTwoPoints) {
    // f = 3 x - 2: f = 7 at x = 3, whichever two points the line is drawn through.
    const auto f = [](double x) { return 3.0 * x - 2.0; };
    const auto x = hfdem::secant_step(1.0, f(1.0), 2.0, f(2.0), 7.0);
    ASSERT_TRUE(x.has_value());
    EXPECT_DOUBLE_EQ(*x, 3.0);
    const auto back = hfdem::secant_step(5.0, f(5.0), 4.0, f(4.0), 7.0);
    ASSERT_TRUE(back.has_value());
    EXPECT_DOUBLE_EQ(*back, 3.0);
    // A flat pair, one point twice, or a non-finite number give no step.
    EXPECT_FALSE(hfdem::secant_step(1.0, 4.0, 2.0, 4.0, 7.0).has_value());
    EXPECT_FALSE(hfdem::secant_step(1.0, 4.0, 1.0, 5.0, 7.0).has_value());
    EXPECT_FALSE(hfdem::secant_step(1.0, std::nan(""), 2.0, 5.0, 7.0).has_value());
}

TEST(CalibrationUpdates, ScalingStepLandsOnAProportionalResponse) {
    // sigma_t = 0.6 sigma_c: one step from any start gives sigma_c = 10 / 0.6.
    const double sigma_c = 15.8e6;
    const double next = hfdem::scaling_step(sigma_c, 0.6 * sigma_c, 10e6);
    EXPECT_NEAR(next, 10e6 / 0.6, 1e-9 * next);
    EXPECT_THROW(hfdem::scaling_step(1.0, 0.0, 1.0), std::invalid_argument);
    EXPECT_THROW(hfdem::scaling_step(1.0, -2.0, 1.0), std::invalid_argument);
    EXPECT_THROW(hfdem::scaling_step(-1.0, 2.0, 1.0), std::invalid_argument);
}

TEST(CalibrationUpdates, LimitStepKeepsAFactorAndTheBounds) {
    EXPECT_DOUBLE_EQ(hfdem::limit_step(1.0, 5.0, 2.0, 0.0, 10.0), 2.0);
    EXPECT_DOUBLE_EQ(hfdem::limit_step(1.0, 0.1, 2.0, 0.0, 10.0), 0.5);
    EXPECT_DOUBLE_EQ(hfdem::limit_step(1.0, 1.5, 2.0, 0.0, 10.0), 1.5);
    EXPECT_DOUBLE_EQ(hfdem::limit_step(0.5, 0.1, 2.0, 0.3, 10.0), 0.3);
    EXPECT_DOUBLE_EQ(hfdem::limit_step(1.0, 1.9, 2.0, 0.0, 1.2), 1.2);
}

TEST(CalibrationUpdates, RoundsToSignificantDigits) {
    // Exactly the double a case file's decimal reads as (1.2e8, not 119999999.99999999).
    EXPECT_EQ(hfdem::round_significant(63.27948, 4), 63.28);
    EXPECT_EQ(hfdem::round_significant(6.327948e10, 4), 6.328e10);
    EXPECT_EQ(hfdem::round_significant(1.199996e8, 4), 1.2e8);
    EXPECT_EQ(hfdem::round_significant(0.0123456, 4), 0.01235);
    EXPECT_EQ(hfdem::round_significant(-157.46, 4), -157.5);
    EXPECT_EQ(hfdem::round_significant(0.0, 4), 0.0);
}

TEST(CalibrationUpdates, RisingResponseStepIsProportionalFirstThenTheSecant) {
    // UCS = 40 MPa + 0.9 tau_c (not proportional to tau_c): target 200 MPa at tau_c = 177.8.
    const auto ucs = [](double tau) { return 40.0 + 0.9 * tau; };
    const double root = 160.0 / 0.9;
    std::vector<ResponsePoint> history = {{157.5, ucs(157.5)}};
    const double first = hfdem::rising_response_step(history, 200.0);
    EXPECT_DOUBLE_EQ(first, 157.5 * 200.0 / ucs(157.5)); // proportional from one point
    EXPECT_GT(std::abs(first - root), 1.0);              // which misses an affine response
    history.push_back({first, ucs(first)});
    EXPECT_NEAR(hfdem::rising_response_step(history, 200.0), root, 1e-9); // the secant is exact
    // A response that fell between the two points (noise, or another parameter moved):
    // the proportional step from the last point, not a secant that would run away.
    const std::vector<ResponsePoint> falling = {{100.0, 150.0}, {120.0, 140.0}};
    EXPECT_DOUBLE_EQ(hfdem::rising_response_step(falling, 200.0), 120.0 * 200.0 / 140.0);
    // A repeated x carries no slope: the last distinct one is used.
    const std::vector<ResponsePoint> repeated = {
        {100.0, ucs(100.0)}, {150.0, ucs(150.0)}, {150.0, ucs(150.0)}};
    EXPECT_NEAR(hfdem::rising_response_step(repeated, 200.0), root, 1e-9);
    EXPECT_THROW(hfdem::rising_response_step({}, 200.0), std::invalid_argument);
}

TEST(CalibrationUpdates, LatticeStepLandsOnTheAffineCurve) {
    // (1 - a) / (3 + a) = 0.2 at a = 1/3, from any point of the curve and any c.
    for (double c : {1.0, 1.5}) {
        const double target = 0.2 * c;
        EXPECT_NEAR(hfdem::lattice_stiffness_ratio_step(0.55, lattice_nu(0.55, c), target),
                    1.0 / 3.0, 1e-12)
            << c;
        EXPECT_NEAR(hfdem::lattice_stiffness_ratio_step(0.1, lattice_nu(0.1, c), target), 1.0 / 3.0,
                    1e-12)
            << c;
    }
    // c / 3 (alpha -> 0) is the most the curve gives: a target above it has no alpha > 0.
    EXPECT_LE(hfdem::lattice_stiffness_ratio_step(0.55, lattice_nu(0.55, 1.0), 0.34), 0.0);
    // Off the curve's range (alpha >= 1 or nu <= 0): a fixed step the way nu must go.
    EXPECT_DOUBLE_EQ(hfdem::lattice_stiffness_ratio_step(1.2, -0.02, 0.1), 0.96);
    EXPECT_DOUBLE_EQ(hfdem::lattice_stiffness_ratio_step(1.2, 0.05, 0.01), 1.5);
}

TEST(CalibrationUpdates, StiffnessRatioIterationFindsAReachableTarget) {
    // A disordered packing's nu lies above the affine curve and is not of its shape.
    const auto nu = [](double a) { return lattice_nu(a, 1.5) + 0.02 * a * a; };
    const double lo = 0.02, hi = 2.0, target = 0.25;
    std::vector<ResponsePoint> history = {{0.55, nu(0.55)}};
    int steps = 0;
    while (!hfdem::within_tolerance(history.back().f, target, 1e-4) && steps < 10) {
        const double a = hfdem::stiffness_ratio_step(history, target, lo, hi);
        history.push_back({a, nu(a)});
        ++steps;
        EXPECT_FALSE(
            hfdem::poisson_ratio_unreachable(a, nu(a), target, 0.05, lo, hi)); // never flagged
    }
    EXPECT_LE(steps, 4);
    EXPECT_NEAR(history.back().f, target, 1e-4 * target);
}

TEST(CalibrationUpdates, StiffnessRatioIterationReachesTheBoundOfAnUnreachableTarget) {
    // nu(a) = 1.2 (1 - a) / (3 + a) is at most 0.4 (a -> 0): 0.45 is out of reach. The
    // iteration goes to the smallest allowed alpha, where the decision flags it.
    const auto nu = [](double a) { return lattice_nu(a, 1.2); };
    const double lo = 0.02, hi = 2.0, target = 0.45;
    std::vector<ResponsePoint> history = {{0.55, nu(0.55)}};
    EXPECT_FALSE(hfdem::poisson_ratio_unreachable(0.55, nu(0.55), target, 0.05, lo, hi));
    for (int k = 0; k < 8 && history.back().x > lo; ++k) {
        const double a = hfdem::stiffness_ratio_step(history, target, lo, hi);
        EXPECT_GE(a, history.back().x / 2.0); // at most a factor 2 a step
        history.push_back({a, nu(a)});
    }
    EXPECT_DOUBLE_EQ(history.back().x, lo);
    EXPECT_TRUE(hfdem::poisson_ratio_unreachable(lo, nu(lo), target, 0.05, lo, hi));
    // Not flagged before the bound, nor at the bound within the tolerance.
    EXPECT_FALSE(hfdem::poisson_ratio_unreachable(0.04, nu(0.04), target, 0.05, lo, hi));
    EXPECT_FALSE(hfdem::poisson_ratio_unreachable(lo, 0.44, target, 0.05, lo, hi));
    // The other side: nu too large at the largest alpha.
    EXPECT_TRUE(hfdem::poisson_ratio_unreachable(hi, 0.1, 0.05, 0.05, lo, hi));
    EXPECT_FALSE(hfdem::poisson_ratio_unreachable(hi, 0.1, 0.2, 0.05, lo, hi));
}

TEST(CalibrationUpdates, ParticleModulusStepFollowsTheModulusRatioInAlpha) {
    // E = E_p (0.8 + 0.3 alpha): at fixed alpha E is proportional to E_p, and alpha moves g.
    const auto g = [](double a) { return 0.8 + 0.3 * a; };
    const double target = 70e9;
    // One point: the ratio as measured, i.e. the plain scaling step at that alpha.
    std::vector<ResponsePoint> history = {{0.55, g(0.55)}};
    EXPECT_NEAR(hfdem::particle_modulus_step(history, 0.55, target), target / g(0.55), 1.0);
    // Two alphas: g interpolated to the next alpha, so the step is exact for a linear g.
    history.push_back({0.3, g(0.3)});
    EXPECT_NEAR(hfdem::particle_modulus_step(history, 0.2, target), target / g(0.2), 1.0);
    // A line that goes through zero before the next alpha: the last ratio instead.
    const std::vector<ResponsePoint> steep = {{0.5, 1.0}, {0.4, 0.5}};
    EXPECT_DOUBLE_EQ(hfdem::particle_modulus_step(steep, 0.1, target), target / 0.5);
}

TEST(CalibrationUpdates, ElasticWindowEndsAtTheFirstCrack) {
    // No crack before half the peak: the case's own window.
    auto w = hfdem::pre_crack_window(0.1, 0.5, 0.8);
    ASSERT_TRUE(w.has_value());
    EXPECT_DOUBLE_EQ(w->low, 0.1);
    EXPECT_DOUBLE_EQ(w->high, 0.5);
    // The first bond breaks at 30 % of the peak: the window ends there.
    w = hfdem::pre_crack_window(0.1, 0.5, 0.3);
    ASSERT_TRUE(w.has_value());
    EXPECT_DOUBLE_EQ(w->low, 0.1);
    EXPECT_DOUBLE_EQ(w->high, 0.3);
    // ... at 15 %: the lower end moves to half of it.
    w = hfdem::pre_crack_window(0.1, 0.5, 0.15);
    ASSERT_TRUE(w.has_value());
    EXPECT_DOUBLE_EQ(w->low, 0.075);
    EXPECT_DOUBLE_EQ(w->high, 0.15);
    // ... at 3 % (below min_high): no elastic part to read.
    EXPECT_FALSE(hfdem::pre_crack_window(0.1, 0.5, 0.03).has_value());
    EXPECT_FALSE(hfdem::pre_crack_window(0.1, 0.5, 0.0).has_value());
}

TEST(CalibrationUpdates, RelaxedStepHalvesWithEachOvershoot) {
    // No overshoot yet (all below the target): the full step.
    const std::vector<ResponsePoint> below = {{0.55, 0.18}, {0.5, 0.2}};
    EXPECT_DOUBLE_EQ(hfdem::relaxed_step(0.5, 0.3, below, 0.25), 0.3);
    // Two swings across the target: a quarter of the step.
    const std::vector<ResponsePoint> swinging = {{0.55, 0.18}, {0.40, 0.42}, {0.62, 0.15}};
    EXPECT_DOUBLE_EQ(hfdem::relaxed_step(0.62, 0.38, swinging, 0.25), 0.56);
}

TEST(CalibrationUpdates, RelaxationTamesASteepResponse) {
    // nu falls steeply between alpha 0.4 and 0.55 (bonds breaking in the fit window):
    // the lattice step, whose curve is much flatter, overshoots each time. With the
    // relaxation the iteration still closes in on the target.
    const auto nu = [](double a) { return 0.3 - 1.6 * (a - 0.47); };
    const double target = 0.25, lo = 0.02, hi = 2.0;
    std::vector<ResponsePoint> history = {{0.55, nu(0.55)}};
    for (int k = 0; k < 12 && !hfdem::within_tolerance(history.back().f, target, 0.02); ++k) {
        const ResponsePoint& last = history.back();
        const std::vector<ResponsePoint> one = {last}; // no secant: the lattice step alone
        const double a = hfdem::relaxed_step(
            last.x, hfdem::stiffness_ratio_step(one, target, lo, hi), history, target);
        history.push_back({a, nu(a)});
    }
    EXPECT_NEAR(history.back().f, target, 0.02 * target);
}
