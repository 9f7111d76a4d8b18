#pragma once

// The update rules of `hfdem calibrate mechanics` (docs/calibration.md) as pure
// functions of measured numbers: no simulation, no I/O, so each is unit-tested on
// synthetic response functions (tests/unit/test_calibration_updates.cpp).

#include <optional>
#include <vector>

namespace hfdem {

// measured / target - 1.
double relative_error(double measured, double target);

// |measured / target - 1| <= tolerance.
bool within_tolerance(double measured, double target, double tolerance);

// The root of the line through (x0, f0) and (x1, f1) at f = target; unset when the two
// responses are equal, the two points coincide or a number is not finite.
std::optional<double> secant_step(double x0, double f0, double x1, double f1, double target);

// x target / measured: the step for a response proportional to x (f = c x). Needs
// positive, finite x, measured and target.
double scaling_step(double x, double measured, double target);

// `proposed` kept within a factor `max_factor` of `current` (>= 1) and within [lo, hi].
double limit_step(double current, double proposed, double max_factor, double lo, double hi);

// Rounds x to `digits` significant decimal digits (the fitted values are written to the
// case file rounded, and each run uses the value written).
double round_significant(double x, int digits);

// One measured point of a response f(x).
struct ResponsePoint {
    double x = 0.0;
    double f = 0.0;
};

// The next x for a response that rises with x and is roughly proportional to it (the
// UCS against the bond shear strength): the secant through the last two points of
// distinct x when it rises, else the proportional step from the last point. Needs a
// non-empty history.
double rising_response_step(const std::vector<ResponsePoint>& history, double target);

// The step from `current` towards `proposed` shortened by half for each time the
// response overshot, i.e. each change of sign of (f - target) between consecutive points
// of the history: a response steeper than the step's model makes the iteration swing
// from one side of the target to the other, and this makes the swings shrink.
double relaxed_step(double current, double proposed, const std::vector<ResponsePoint>& history,
                    double target);

// The first-order 2D disk-lattice Poisson's ratio: nu = c (1 - alpha) / (3 + alpha),
// the affine value (c = 1) of a regular lattice of normal and shear springs with
// alpha = k_s / k_n, scaled by c to the measured point. The alpha where this curve
// through (alpha, nu) reaches `target`: at or below 0 when the curve never does
// (target >= c / 3). Where the curve does not apply (alpha >= 1 or nu <= 0), a step of
// x 0.8 or x 1.25 the way nu must go (nu falls as alpha rises).
double lattice_stiffness_ratio_step(double alpha, double nu, double target);

// The next stiffness ratio for the Poisson's ratio target: the secant through the last
// two points of distinct alpha when nu falls between them, else the lattice step from
// the last point; within [lo, hi] and a factor 2 of the last alpha. Needs a non-empty
// history (x = alpha, f = nu).
double stiffness_ratio_step(const std::vector<ResponsePoint>& history, double target, double lo,
                            double hi);

// The macroscopic modulus E = E_p g(alpha) is proportional to the particle modulus at a
// fixed stiffness ratio (and fabric). The particle modulus that gives `target` at the
// next ratio `next_alpha`: g (x = alpha, f = E / E_p of each run) interpolated linearly
// through the last two points of distinct alpha (the last point's g when there are not
// two, or when the line gives g <= 0 there), then E_p = target / g.
double particle_modulus_step(const std::vector<ResponsePoint>& modulus_ratio_history,
                             double next_alpha, double target);

// Whether the Poisson's ratio target is out of reach: nu falls as alpha rises, so the
// largest nu is the one at the smallest allowed alpha (`alpha_lo`) and the smallest the
// one at `alpha_hi`. Unreachable when alpha is at a bound and the nu measured there is
// still beyond the target on the far side by more than the tolerance.
bool poisson_ratio_unreachable(double alpha, double nu, double target, double tolerance,
                               double alpha_lo, double alpha_hi);

// The elastic part of a UCS test that the calibration reads E and nu from, as fractions
// of the peak stress: [low, high] (the case's elastic fit, 10 % to 50 %) ended where the
// first bond breaks, `first_crack` (the stress of the last sample before it, over the
// peak), so that bond failures do not enter nu; the lower end then moves to half the
// upper one where it would not be below it. Unset when the first bond breaks below
// `min_high` of the peak: no elastic part to read (the caller uses [low, high]).
struct ElasticWindow {
    double low = 0.0;
    double high = 0.0;
};
std::optional<ElasticWindow> pre_crack_window(double low, double high, double first_crack,
                                              double min_high = 0.05);

} // namespace hfdem
