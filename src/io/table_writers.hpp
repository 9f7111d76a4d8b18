#pragma once

#include "analysis/stress_map.hpp"
#include "fracture/crack.hpp"
#include "mechanics/bond_law.hpp"
#include "model/bonds.hpp"
#include "model/particles.hpp"

#include <optional>
#include <span>
#include <string>

namespace hfdem {

// CSV texts of the state and of the crack catalogue (engineering units in the headers).
std::string particles_csv(const Particles& particles);
// `stresses`: the E3 stresses of the bonds (bond_stress), one per bond.
std::string bonds_csv(const Bonds& bonds, std::span<const BondStress> stresses);
// With `injection_time` (s on the run's clock), a time_since_injection_s column follows
// time_s (empty for the cracks before it).
std::string cracks_csv(const CrackCatalogue& cracks,
                       std::optional<double> injection_time = std::nullopt);
// A stress map (E22): header x_mm,y_mm,sigma_1_mpa,sigma_2_mpa,valid and one row per grid
// point, row by row (x fastest), compression positive, sigma_1 >= sigma_2; a point that
// is not valid has valid = 0 and empty stress fields.
std::string stress_map_csv(const StressMap& map);

} // namespace hfdem
