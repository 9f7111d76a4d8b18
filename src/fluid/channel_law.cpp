#include "fluid/channel_law.hpp"

#include <algorithm>
#include <stdexcept>

namespace hfdem {

double channel_aperture(double normal_force, double opening, double zero_load_aperture,
                        double closure_force) {
    if (normal_force > 0.0) {
        return zero_load_aperture * closure_force / (normal_force + closure_force); // E15
    }
    return zero_load_aperture + std::max(0.0, opening); // E16
}

void evaluate_channels(const ChannelLawInputs& in, const ChannelLawParameters& law,
                       const FluidProperties& fluid, double thickness, std::span<double> aperture,
                       std::span<double> conductance) {
    const std::size_t n = in.normal_force.size();
    if (in.opening.size() != n || in.radius_i.size() != n || in.radius_j.size() != n ||
        aperture.size() != n || conductance.size() != n) {
        throw std::invalid_argument("evaluate_channels: arrays of different sizes");
    }
    for (std::size_t k = 0; k < n; ++k) {
        const double length = channel_length(in.radius_i[k], in.radius_j[k]);
        const double f0 = closure_force(length, thickness, law.closure_stress); // D = L_p (E2)
        aperture[k] =
            channel_aperture(in.normal_force[k], in.opening[k], law.zero_load_aperture, f0);
        conductance[k] = channel_conductance(aperture[k], length, thickness, fluid.viscosity);
    }
}

} // namespace hfdem
