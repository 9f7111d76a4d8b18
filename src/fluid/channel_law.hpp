#pragma once

#include <cstddef>
#include <span>

namespace hfdem {

// Parameters of the channel law (spec section 8, E14-E16), SI units.
struct ChannelLawParameters {
    // w0: aperture of two particles that just touch (F = 0). It sets the permeability
    // of the whole model; calibrated by the permeability test (spec Table 1: 7.028e-7 m
    // for model A, 5.775e-7 m for model B).
    double zero_load_aperture = 7.028e-7; // m
    // sigma_0: the closure stress, F0 = sigma_0 D t is the compressive normal force
    // that halves the aperture (E15) [choice]. 6 MPa is the mean normal stress
    // F/(D t) a contact carries at the reference confinement (10 and 5 MPa, mean
    // 7.5 MPa) in the packings of models A and B: see docs/fluid-model.md.
    double closure_stress = 6.0e6; // Pa
};

// The fluid that fills the channels and domains.
struct FluidProperties {
    double viscosity = 1.0e-4;   // mu, Pa s (low-viscosity case; 0.1 for the high one)
    double bulk_modulus = 2.0e9; // K_f, Pa
};

// L_p = 4 r_i r_j / (r_i + r_j) (E14): the channel length, equal to the bond width D (E2).
inline double channel_length(double radius_i, double radius_j) {
    return 4.0 * radius_i * radius_j / (radius_i + radius_j);
}

// F0 = sigma_0 D t: the compressive force that halves the aperture (E15) [choice].
inline double closure_force(double width, double thickness, double closure_stress) {
    return closure_stress * width * thickness;
}

// The aperture of one channel (E15, E16). `normal_force` is the spring normal force of
// the pair (compression positive, no dashpot; 0 when the pair has no spring, i.e. no
// contact), `opening` = d - d0 with d0 the distance of zero spring force (L0 for a bond,
// r_i + r_j for a contact). For F > 0: w = w0 F0 / (F + F0) (E15); otherwise
// w = w0 + max(0, d - d0) (E16). The two meet at F = 0 (w = w0).
double channel_aperture(double normal_force, double opening, double zero_load_aperture,
                        double closure_force);

// Cubic-law conductance C = w^3 t / (12 mu L_p) (E14), m^3 / (Pa s): the flow through
// the channel is Q = C (P_a - P_b), from a to b.
inline double channel_conductance(double aperture, double length, double thickness,
                                  double viscosity) {
    return aperture * aperture * aperture * thickness / (12.0 * viscosity * length);
}

// The flow of E14 from domain a to domain b, m^3/s (negative: from b to a).
inline double channel_flow(double conductance, double pressure_a, double pressure_b) {
    return conductance * (pressure_a - pressure_b);
}

// Per-channel inputs for the batch evaluation, one entry per channel, plain arrays.
struct ChannelLawInputs {
    std::span<const double> normal_force; // spring normal force F (compression positive), N
    std::span<const double> opening;      // d - d0, m
    std::span<const double> radius_i;     // m
    std::span<const double> radius_j;     // m
};

// Apertures and conductances of every channel (E14-E16). `aperture` and `conductance`
// must have the size of the inputs; nothing is allocated.
void evaluate_channels(const ChannelLawInputs& in, const ChannelLawParameters& law,
                       const FluidProperties& fluid, double thickness, std::span<double> aperture,
                       std::span<double> conductance);

} // namespace hfdem
