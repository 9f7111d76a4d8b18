#pragma once

#include "fracture/crack.hpp"
#include "model/bonds.hpp"
#include "model/particles.hpp"

#include <string>

namespace hfdem {

// CSV texts of the state and of the crack catalogue (engineering units in the headers).
std::string particles_csv(const Particles& particles);
std::string bonds_csv(const Bonds& bonds, double thickness);
std::string cracks_csv(const CrackCatalogue& cracks);

} // namespace hfdem
