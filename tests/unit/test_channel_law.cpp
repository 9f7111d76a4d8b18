// The channel law (spec section 8, E14-E16), expected values derived by hand.

#include "fluid/channel_law.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <stdexcept>
#include <vector>

using namespace hfdem;

namespace {

constexpr double w0 = 7.0e-7; // m
constexpr double f0 = 1.5e4;  // N

} // namespace

TEST(ChannelLaw, ChannelLengthIsHarmonicMeanWidth) {
    // L_p = 4 r_i r_j / (r_i + r_j): equal radii give the diameter 2 r; 1 mm and 3 mm
    // give 4 * 3 / 4 = 3 mm (E14, the same as the bond width D of E2).
    EXPECT_DOUBLE_EQ(channel_length(1e-3, 1e-3), 2e-3);
    EXPECT_DOUBLE_EQ(channel_length(1e-3, 3e-3), 3e-3);
}

TEST(ChannelLaw, ClosureForceIsStressTimesContactArea) {
    // F0 = sigma_0 D t: 6 MPa over a 3 mm x 1 m contact is 18 kN.
    EXPECT_DOUBLE_EQ(closure_force(3e-3, 1.0, 6e6), 18e3);
}

TEST(ChannelLaw, CompressedApertureFollowsE15) {
    // w = w0 F0 / (F + F0): F = F0 halves it, F = 3 F0 quarters it.
    EXPECT_DOUBLE_EQ(channel_aperture(f0, 0.0, w0, f0), w0 / 2.0);
    EXPECT_DOUBLE_EQ(channel_aperture(3.0 * f0, 0.0, w0, f0), w0 / 4.0);
    // The opening argument plays no part under compression (a compressed pair has d < d0).
    EXPECT_DOUBLE_EQ(channel_aperture(f0, -1e-6, w0, f0), w0 / 2.0);
}

TEST(ChannelLaw, OpenedApertureFollowsE16) {
    // Tension or no contact: w = w0 + max(0, d - d0).
    EXPECT_DOUBLE_EQ(channel_aperture(-100.0, 2e-6, w0, f0), w0 + 2e-6);
    EXPECT_DOUBLE_EQ(channel_aperture(0.0, 5e-5, w0, f0), w0 + 5e-5); // apart, no spring
    EXPECT_DOUBLE_EQ(channel_aperture(-1.0, -1e-9, w0, f0), w0);      // max(0, .) clips
}

TEST(ChannelLaw, E15AndE16MeetAtZeroForce) {
    // At F = 0 (and d = d0) both branches give w0, and the law is continuous across it.
    EXPECT_DOUBLE_EQ(channel_aperture(0.0, 0.0, w0, f0), w0);
    const double tiny_force = 1e-9 * f0;
    const double from_e15 = channel_aperture(tiny_force, 0.0, w0, f0);
    const double from_e16 = channel_aperture(-tiny_force, 1e-15, w0, f0);
    EXPECT_NEAR(from_e15, w0, 1e-8 * w0);
    EXPECT_NEAR(from_e16, w0, 1e-8 * w0);
}

TEST(ChannelLaw, PoiseuilleFluxIsExactlyE14) {
    // Plane Poiseuille flow between plates a distance w apart, pressure gradient G = dP/L:
    // u(y) = G y (w - y) / (2 mu); Q = t * integral_0^w u dy. Simpson's rule is exact for
    // the quadratic profile: Q = t w/6 (u(0) + 4 u(w/2) + u(w)) = t w/6 * 4 G w^2 / (8 mu)
    // = G w^3 t / (12 mu).
    const double w = 1e-5, t = 1.0, mu = 1e-3, length = 2e-3, dp = 1e5;
    const double gradient = dp / length;
    const auto u = [&](double y) { return gradient * y * (w - y) / (2.0 * mu); };
    const double q_profile = t * w / 6.0 * (u(0.0) + 4.0 * u(w / 2.0) + u(w));
    const double c = channel_conductance(w, length, t, mu);
    EXPECT_NEAR(channel_flow(c, dp, 0.0), q_profile, 1e-14 * q_profile);
    // By hand: w^3 = 1e-15, 12 mu L = 2.4e-5 -> C = 4.1666...e-11; Q = C dP = 4.1666...e-6.
    EXPECT_NEAR(c, 1e-15 / 2.4e-5, 1e-25);
    EXPECT_NEAR(channel_flow(c, dp, 0.0), 1e-15 / 2.4e-5 * 1e5, 1e-20);
    // From the higher to the lower pressure: the sign flips with the ends.
    EXPECT_DOUBLE_EQ(channel_flow(c, 0.0, dp), -channel_flow(c, dp, 0.0));
}

TEST(ChannelLaw, BatchEvaluationMatchesThePairLaw) {
    const std::vector<double> force = {2e4, 0.0, -5.0};
    const std::vector<double> opening = {-1e-7, 0.0, 3e-6};
    const std::vector<double> ri = {1e-3, 0.5e-3, 2e-3};
    const std::vector<double> rj = {1e-3, 1.0e-3, 0.5e-3};
    ChannelLawParameters law;
    law.zero_load_aperture = w0;
    law.closure_stress = 5e6;
    FluidProperties fluid;
    fluid.viscosity = 1e-4;
    std::vector<double> aperture(3), conductance(3);
    evaluate_channels({force, opening, ri, rj}, law, fluid, 1.0, aperture, conductance);
    // Channel 0: L_p = D = 2 mm, F0 = 5 MPa * 2 mm * 1 m = 1e4 N, F = 2 F0 -> w = w0 / 3.
    EXPECT_DOUBLE_EQ(aperture[0], w0 / 3.0);
    EXPECT_DOUBLE_EQ(conductance[0], std::pow(w0 / 3.0, 3) / (12.0 * 1e-4 * 2e-3));
    // Channel 1: F = 0, d = d0 -> w0; L_p = 4 * 0.5 * 1 / 1.5 mm.
    EXPECT_DOUBLE_EQ(aperture[1], w0);
    EXPECT_DOUBLE_EQ(conductance[1], std::pow(w0, 3) / (12.0 * 1e-4 * (2.0e-3 / 1.5)));
    // Channel 2: tension, opened 3 um -> w0 + 3 um.
    EXPECT_DOUBLE_EQ(aperture[2], w0 + 3e-6);

    std::vector<double> short_output(2);
    EXPECT_THROW(
        evaluate_channels({force, opening, ri, rj}, law, fluid, 1.0, short_output, conductance),
        std::invalid_argument);
}
