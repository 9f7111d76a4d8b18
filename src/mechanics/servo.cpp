#include "mechanics/servo.hpp"

#include <algorithm>

namespace hfdem {

double servo_inward_velocity(double target_stress, double stress, double contact_stiffness,
                             double length, double thickness, double dt,
                             const ServoParameters& servo) {
    const double max_speed = servo.max_step / dt;
    if (contact_stiffness <= 0.0) // not touching: approach at the largest allowed speed
        return target_stress > 0.0 ? max_speed : 0.0;
    const double gain = servo.gain_fraction * length * thickness / (contact_stiffness * dt);
    return std::clamp(gain * (target_stress - stress), -max_speed, max_speed);
}

} // namespace hfdem
