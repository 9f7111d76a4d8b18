#pragma once

namespace hfdem {

// Servo control of a confining wall (spec section 6). The wall's inward velocity is
// G (sigma_target - sigma), with the gain chosen so that, were the specimen as stiff
// as the wall's current contacts (sum k_n), one step would close the stress error by
// `gain_fraction` of itself: G = gain_fraction * length * t / (sum k_n * dt). The wall
// never moves more than `max_step` per step (a fraction of r_min).
struct ServoParameters {
    double gain_fraction = 0.5;
    double max_step = 0.0; // m per step
};

double servo_inward_velocity(double target_stress, double stress, double contact_stiffness,
                             double length, double thickness, double dt,
                             const ServoParameters& servo);

} // namespace hfdem
