// Regression of the pair laws on hand-built configurations: the bond law (spec section
// 2), the frictional contact and wall laws (section 4) and the channel law (section 8,
// E14-E16). Each law's inputs and outputs are in tests/regression/data/<law>.json and
// must be reproduced exactly (the laws are deterministic arithmetic).

#include "core/constants.hpp"
#include "fluid/channel_law.hpp"
#include "mechanics/bond_law.hpp"
#include "mechanics/contact_law.hpp"
#include "mechanics/pair_force.hpp"
#include "model/material.hpp"
#include "regression_data.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <string>
#include <vector>

using namespace hfdem;
using namespace hfdem::regression;

namespace {

double disk_mass(double radius, double density, double thickness) {
    return density * pi * radius * radius * thickness;
}

// `v` / |v| (no trigonometry: the inputs do not depend on the maths library).
Vec2 unit(Vec2 v) {
    return v / norm(v);
}

Json pair_force_json(const PairForce& f) {
    return {{"force_on_j", vec(f.force_on_j)},
            {"moment_i", number(f.moment_i)},
            {"moment_j", number(f.moment_j)}};
}

Json kinematics_json(const PairKinematics& k) {
    return {{"normal", vec(k.normal)},
            {"distance", number(k.distance)},
            {"normal_velocity", number(k.normal_velocity)},
            {"sliding_velocity", number(k.sliding_velocity)}};
}

Json springs_json(const PairSprings& s) {
    return {{"length", number(s.length)},
            {"width", number(s.width)},
            {"normal_stiffness", number(s.normal_stiffness)},
            {"shear_stiffness", number(s.shear_stiffness)},
            {"rotational_stiffness", number(s.rotational_stiffness)},
            {"normal_damping", number(s.normal_damping)},
            {"shear_damping", number(s.shear_damping)}};
}

Json rock_json(const RockMaterial& rock) {
    return {{"density", number(rock.density)},
            {"young_modulus", number(rock.young_modulus)},
            {"stiffness_ratio", number(rock.stiffness_ratio)},
            {"thickness", number(rock.thickness)}};
}

// Two disks: i at x_i, j at x_i + distance n, with their velocities and spins.
struct PairSetup {
    std::string name;
    std::string description;
    double radius_i = 0.0;
    double radius_j = 0.0;
    Vec2 axis;        // n = (x_j - x_i) / d is axis / |axis|
    double gap = 0.0; // d - (r_i + r_j): > 0 stretched / apart, < 0 compressed / overlapping
    Vec2 velocity_i{};
    Vec2 velocity_j{};
    double spin_i = 0.0;
    double spin_j = 0.0;
    double beta = 1.0;              // dashpot factor of E13
    double shear_force_prior = 0.0; // spring shear force carried from the previous step
    double moment_prior = 0.0;      // bond moment carried from the previous step (bonds only)
};

constexpr double dt = 1e-8; // s

Json pair_inputs(const PairSetup& c, Vec2 xi, Vec2 xj) {
    return {{"radius_i", number(c.radius_i)},
            {"radius_j", number(c.radius_j)},
            {"x_i", vec(xi)},
            {"x_j", vec(xj)},
            {"v_i", vec(c.velocity_i)},
            {"v_j", vec(c.velocity_j)},
            {"spin_i", number(c.spin_i)},
            {"spin_j", number(c.spin_j)},
            {"beta", number(c.beta)},
            {"shear_force_prior", number(c.shear_force_prior)},
            {"dt", number(dt)}};
}

} // namespace

TEST(ForceLawRegression, BondLaw) {
    const RockMaterial rock; // the spec's Table 1 defaults (66 GPa, alpha 0.55, t = 1 m)
    const std::vector<PairSetup> setups = {
        {.name = "compression",
         .description = "shortened by 0.2 um along (2, 1), at rest, no dashpots",
         .radius_i = 1e-3,
         .radius_j = 3e-3,
         .axis = {2.0, 1.0},
         .gap = -2e-7,
         .beta = 0.0},
        {.name = "tension_damped",
         .description = "stretched by 0.15 um and separating at 0.01 m/s, beta = 1",
         .radius_i = 0.8e-3,
         .radius_j = 0.6e-3,
         .axis = {-3.0, 4.0},
         .gap = 1.5e-7,
         .velocity_j = unit({-3.0, 4.0}) * 0.01},
        {.name = "shear_damped",
         .description = "j slides at 0.2 m/s along s, 500 N of shear carried, beta = 0.5",
         .radius_i = 1e-3,
         .radius_j = 1e-3,
         .axis = {1.0, -1.0},
         .velocity_j = perp(unit({1.0, -1.0})) * 0.2,
         .beta = 0.5,
         .shear_force_prior = 500.0},
        {.name = "rotation_damped",
         .description = "spins 40 and -25 rad/s, 0.3 N m of moment carried, beta = 1",
         .radius_i = 0.7e-3,
         .radius_j = 0.9e-3,
         .axis = {-5.0, -2.0},
         .spin_i = 40.0,
         .spin_j = -25.0,
         .moment_prior = 0.3},
        {.name = "combined",
         .description = "compressed, sliding, spinning, all springs loaded, beta = 0.8",
         .radius_i = 0.55e-3,
         .radius_j = 0.95e-3,
         .axis = {1.0, 3.0},
         .gap = -5e-8,
         .velocity_i = {0.03, -0.02},
         .velocity_j = {-0.01, 0.04},
         .spin_i = 12.0,
         .spin_j = 7.5,
         .beta = 0.8,
         .shear_force_prior = -120.0,
         .moment_prior = -0.05},
    };
    Json cases = Json::array();
    for (const PairSetup& c : setups) {
        const Vec2 n = unit(c.axis);
        const Vec2 xi{1e-3, 2e-3};
        const Vec2 xj = xi + (c.radius_i + c.radius_j + c.gap) * n;
        const double mi = disk_mass(c.radius_i, rock.density, rock.thickness);
        const double mj = disk_mass(c.radius_j, rock.density, rock.thickness);
        DampingParameters damping;
        damping.beta = c.beta;
        const PairSprings springs = pair_springs(c.radius_i, c.radius_j, mi, mj, rock, damping);
        // Bonded touching (as Simulation::bond_touching_pairs): L0 = r_i + r_j.
        Bond bond = make_bond(0, 1, c.radius_i + c.radius_j, springs);
        bond.shear_force = c.shear_force_prior;
        bond.moment = c.moment_prior;
        const PairKinematics k =
            pair_kinematics(xi, xj, c.velocity_i, c.velocity_j, c.spin_i, c.spin_j);
        const PairForce f = evaluate_bond(bond, k, dt);
        const BondStress stress = bond_stress(bond, rock.thickness);

        Json inputs = pair_inputs(c, xi, xj);
        inputs["mass_i"] = number(mi);
        inputs["mass_j"] = number(mj);
        inputs["rest_distance"] = number(bond.rest_distance);
        inputs["moment_prior"] = number(c.moment_prior);
        Json outputs = {{"springs", springs_json(springs)}, {"kinematics", kinematics_json(k)}};
        outputs.update(pair_force_json(f));
        outputs["bond_after"] = {{"normal_force", number(bond.normal_force)},
                                 {"shear_force", number(bond.shear_force)},
                                 {"moment", number(bond.moment)}};
        outputs["stress"] = {{"normal", number(stress.normal)}, {"shear", number(stress.shear)}};
        cases.push_back({{"name", c.name},
                         {"description", c.description},
                         {"inputs", inputs},
                         {"outputs", outputs}});
    }
    const Json document = {
        {"description",
         "The bond law (src/mechanics/bond_law.hpp): pair_springs (E1-E4, E13), make_bond "
         "at the touching distance L0 = r_i + r_j, one evaluate_bond step (E5-E7, E13) and "
         "bond_stress (E8). Deterministic arithmetic: compared exactly."},
        {"tolerance", exact()},
        {"rock", rock_json(rock)},
        {"cases", cases}};
    check_against_reference("bond_law.json", document);
}

TEST(ForceLawRegression, ContactLaw) {
    const RockMaterial rock;
    const double friction = rock.friction; // mu_p = 0.5
    const std::vector<PairSetup> setups = {
        {.name = "compression_damped",
         .description = "overlap 2 um, i approaching at 0.05 m/s, beta = 1",
         .radius_i = 1e-3,
         .radius_j = 3e-3,
         .axis = {2.0, 1.0},
         .gap = -2e-6,
         .velocity_i = unit({2.0, 1.0}) * 0.05},
        {.name = "separating_no_tension",
         .description = "overlap 0.1 um, separating at 2 m/s: the dashpot would pull, clipped "
                        "to 0",
         .radius_i = 0.8e-3,
         .radius_j = 0.6e-3,
         .axis = {-3.0, 4.0},
         .gap = -1e-7,
         .velocity_j = unit({-3.0, 4.0}) * 2.0,
         .shear_force_prior = 50.0},
        {.name = "shear_stick_damped",
         .description = "overlap 1 um, j slides at 0.01 m/s, 100 N of shear carried, below "
                        "mu F_n, beta = 1",
         .radius_i = 1e-3,
         .radius_j = 1e-3,
         .axis = {1.0, -1.0},
         .gap = -1e-6,
         .velocity_j = perp(unit({1.0, -1.0})) * 0.01,
         .shear_force_prior = 100.0},
        {.name = "shear_slip",
         .description = "overlap 0.5 um, 20 kN of shear carried: at the Coulomb limit",
         .radius_i = 0.7e-3,
         .radius_j = 0.9e-3,
         .axis = {-5.0, -2.0},
         .gap = -5e-7,
         .velocity_j = perp(unit({-5.0, -2.0})) * -0.05,
         .shear_force_prior = 2e4},
        {.name = "rotation_damped",
         .description = "overlap 1.5 um, spins 40 and -25 rad/s, beta = 0.5",
         .radius_i = 0.55e-3,
         .radius_j = 0.95e-3,
         .axis = {1.0, 3.0},
         .gap = -1.5e-6,
         .velocity_i = {0.03, -0.02},
         .velocity_j = {-0.01, 0.04},
         .spin_i = 40.0,
         .spin_j = -25.0,
         .beta = 0.5,
         .shear_force_prior = -30.0},
        {.name = "apart",
         .description = "gap 1 um with 80 N of shear carried: no force, history cleared",
         .radius_i = 1e-3,
         .radius_j = 2e-3,
         .axis = {4.0, 1.0},
         .gap = 1e-6,
         .velocity_j = {0.1, 0.0},
         .spin_i = 5.0,
         .shear_force_prior = 80.0},
    };
    Json cases = Json::array();
    for (const PairSetup& c : setups) {
        const Vec2 n = unit(c.axis);
        const Vec2 xi{-2e-3, 0.5e-3};
        const Vec2 xj = xi + (c.radius_i + c.radius_j + c.gap) * n;
        const double mi = disk_mass(c.radius_i, rock.density, rock.thickness);
        const double mj = disk_mass(c.radius_j, rock.density, rock.thickness);
        DampingParameters damping;
        damping.beta = c.beta;
        // The contact's springs as Simulation gives a new contact: those of the pair.
        const PairSprings springs = pair_springs(c.radius_i, c.radius_j, mi, mj, rock, damping);
        SpringState contact{springs.normal_stiffness, springs.shear_stiffness,
                            springs.normal_damping,   springs.shear_damping,
                            c.shear_force_prior,      0.0};
        const PairKinematics k =
            pair_kinematics(xi, xj, c.velocity_i, c.velocity_j, c.spin_i, c.spin_j);
        const PairForce f = evaluate_contact(contact, k, c.radius_i, c.radius_j, friction, dt);
        Json inputs = pair_inputs(c, xi, xj);
        inputs["mass_i"] = number(mi);
        inputs["mass_j"] = number(mj);
        inputs["friction"] = number(friction);
        Json outputs = {{"springs", springs_json(springs)}, {"kinematics", kinematics_json(k)}};
        outputs.update(pair_force_json(f));
        outputs["contact_after"] = {{"normal_force", number(contact.normal_force)},
                                    {"shear_force", number(contact.shear_force)}};
        cases.push_back({{"name", c.name},
                         {"description", c.description},
                         {"inputs", inputs},
                         {"outputs", outputs}});
    }
    const Json document = {
        {"description",
         "The frictional contact law (src/mechanics/contact_law.hpp, evaluate_contact): "
         "linear springs of pair_springs, no tension, Coulomb limit mu F_n without a shear "
         "dashpot while sliding, Cundall-Strack levers r - delta/2; one step. Deterministic "
         "arithmetic: compared exactly."},
        {"tolerance", exact()},
        {"rock", rock_json(rock)},
        {"cases", cases}};
    check_against_reference("contact_law.json", document);
}

namespace {

// A particle against a wall: overlap r - (distance to the wall), the wall's normal into
// the particle, the particle's velocity relative to the wall.
struct WallSetup {
    std::string name;
    std::string description;
    double radius = 0.0;
    double overlap = 0.0;
    Vec2 normal;
    Vec2 relative_velocity{};
    double spin = 0.0;
    double friction = 0.0; // mu_w
    double beta = 1.0;
    double shear_force_prior = 0.0;
};

} // namespace

TEST(ForceLawRegression, WallLaw) {
    const RockMaterial rock;
    const WallMaterial wall; // 200 GPa, nu 0.3
    const std::vector<WallSetup> setups = {
        {.name = "compression_damped",
         .description = "bottom wall, overlap 0.1 um, approaching at 0.02 m/s, beta = 1",
         .radius = 1e-3,
         .overlap = 1e-7,
         .normal = {0.0, 1.0},
         .relative_velocity = {0.0, -0.02}},
        {.name = "separating_no_tension",
         .description = "top wall, overlap 0.05 um, leaving at 3 m/s: clipped to 0",
         .radius = 0.8e-3,
         .overlap = 5e-8,
         .normal = {0.0, -1.0},
         .relative_velocity = {0.0, -3.0}},
        {.name = "shear_stick_damped",
         .description = "left wall, mu_w = 0.3, overlap 0.2 um, sliding at 0.005 m/s, 200 N "
                        "carried",
         .radius = 0.6e-3,
         .overlap = 2e-7,
         .normal = {1.0, 0.0},
         .relative_velocity = {0.001, 0.005},
         .friction = 0.3,
         .shear_force_prior = 200.0},
        {.name = "shear_slip",
         .description = "right wall, mu_w = 0.3, overlap 0.1 um, 1e5 N carried: Coulomb limit",
         .radius = 0.9e-3,
         .overlap = 1e-7,
         .normal = {-1.0, 0.0},
         .relative_velocity = {0.0, -0.01},
         .friction = 0.3,
         .beta = 0.7,
         .shear_force_prior = 1e5},
        {.name = "rotation_damped",
         .description = "bottom wall, mu_w = 0.3, overlap 0.3 um, spin 30 rad/s, beta = 1",
         .radius = 0.75e-3,
         .overlap = 3e-7,
         .normal = {0.0, 1.0},
         .spin = 30.0,
         .friction = 0.3},
        {.name = "frictionless_sliding",
         .description = "bottom wall, mu_w = 0 (the reference walls), sliding at 1 m/s",
         .radius = 1e-3,
         .overlap = 1e-7,
         .normal = {0.0, 1.0},
         .relative_velocity = {1.0, 0.0},
         .spin = 10.0},
        {.name = "apart",
         .description = "0.1 um off the wall with 50 N carried: no force, history cleared",
         .radius = 1e-3,
         .overlap = -1e-7,
         .normal = {0.0, 1.0},
         .relative_velocity = {0.0, -0.1},
         .friction = 0.3,
         .shear_force_prior = 50.0},
    };
    // The wall springs of Simulation (mirror half-bond, section 4): E* from both
    // materials, k_n = 2 E* t, k_s = alpha k_n, m_ij = 2 m, C_n = beta 2 sqrt(m_ij k_n).
    const double e_star =
        1.0 / ((1.0 - rock.poisson_ratio * rock.poisson_ratio) / rock.young_modulus +
               (1.0 - wall.poisson_ratio * wall.poisson_ratio) / wall.young_modulus);
    const double kn = 2.0 * e_star * rock.thickness;
    const double ks = rock.stiffness_ratio * kn;
    Json cases = Json::array();
    for (const WallSetup& c : setups) {
        const double mass = disk_mass(c.radius, rock.density, rock.thickness);
        const double cn = c.beta * 2.0 * std::sqrt(2.0 * mass * kn);
        const double cs = cn * std::sqrt(rock.stiffness_ratio);
        SpringState contact{kn, ks, cn, cs, c.shear_force_prior, 0.0};
        const PairForce f = evaluate_wall_contact(contact, c.overlap, c.normal, c.relative_velocity,
                                                  c.spin, c.radius, c.friction, dt);
        const Json inputs = {{"radius", number(c.radius)},
                             {"mass", number(mass)},
                             {"overlap", number(c.overlap)},
                             {"normal", vec(c.normal)},
                             {"relative_velocity", vec(c.relative_velocity)},
                             {"spin", number(c.spin)},
                             {"friction", number(c.friction)},
                             {"beta", number(c.beta)},
                             {"normal_stiffness", number(kn)},
                             {"shear_stiffness", number(ks)},
                             {"normal_damping", number(cn)},
                             {"shear_damping", number(cs)},
                             {"shear_force_prior", number(c.shear_force_prior)},
                             {"dt", number(dt)}};
        const Json outputs = {{"force_on_particle", vec(f.force_on_j)},
                              {"moment_on_particle", number(f.moment_j)},
                              {"contact_after",
                               {{"normal_force", number(contact.normal_force)},
                                {"shear_force", number(contact.shear_force)}}}};
        cases.push_back({{"name", c.name},
                         {"description", c.description},
                         {"inputs", inputs},
                         {"outputs", outputs}});
    }
    const Json document = {
        {"description",
         "The wall law (src/mechanics/contact_law.hpp, evaluate_wall_contact): a particle "
         "against a rigid wall with the springs Simulation gives it (k_n = 2 E* t, "
         "k_s = alpha k_n, C_n = beta 2 sqrt(2 m k_n), C_s = C_n sqrt(alpha)); one step. "
         "Deterministic arithmetic: compared exactly."},
        {"tolerance", exact()},
        {"materials",
         {{"rock_young_modulus", number(rock.young_modulus)},
          {"rock_poisson_ratio", number(rock.poisson_ratio)},
          {"rock_stiffness_ratio", number(rock.stiffness_ratio)},
          {"rock_density", number(rock.density)},
          {"thickness", number(rock.thickness)},
          {"wall_young_modulus", number(wall.young_modulus)},
          {"wall_poisson_ratio", number(wall.poisson_ratio)}}},
        {"cases", cases}};
    check_against_reference("wall_law.json", document);
}

namespace {

struct ChannelSetup {
    std::string name;
    std::string description;
    double normal_force = 0.0; // spring normal force, compression positive
    double opening = 0.0;      // d - d0
    double radius_i = 0.0;
    double radius_j = 0.0;
    double pressure_a = 0.0;
    double pressure_b = 0.0;
};

} // namespace

TEST(ForceLawRegression, ChannelLaw) {
    ChannelLawParameters law;
    law.zero_load_aperture = 5.775e-7; // model B
    law.closure_stress = 6e6;
    FluidProperties fluid;
    fluid.viscosity = 1e-4;
    const double thickness = 1.0;
    const std::vector<ChannelSetup> setups = {
        {.name = "compression",
         .description = "F = 9 kN on equal 1 mm disks (F0 = 12 kN): E15",
         .normal_force = 9e3,
         .opening = -1e-7,
         .radius_i = 1e-3,
         .radius_j = 1e-3,
         .pressure_a = 2e6,
         .pressure_b = 0.5e6},
        {.name = "heavy_compression",
         .description = "F = 150 kN on 0.6 / 0.9 mm disks: E15 far down",
         .normal_force = 1.5e5,
         .opening = -2e-6,
         .radius_i = 0.6e-3,
         .radius_j = 0.9e-3,
         .pressure_a = 0.1e6,
         .pressure_b = 3e6},
        {.name = "touching",
         .description = "F = 0, d = d0: both branches give w0",
         .normal_force = 0.0,
         .opening = 0.0,
         .radius_i = 0.8e-3,
         .radius_j = 0.5e-3,
         .pressure_a = 1e6,
         .pressure_b = 0.0},
        {.name = "tension_opened",
         .description = "F = -300 N, opened by 2.5 um: E16",
         .normal_force = -300.0,
         .opening = 2.5e-6,
         .radius_i = 0.7e-3,
         .radius_j = 0.95e-3,
         .pressure_a = 5e6,
         .pressure_b = 4e6},
        {.name = "apart",
         .description = "no spring (F = 0), gap 40 um: E16",
         .normal_force = 0.0,
         .opening = 4e-5,
         .radius_i = 1e-3,
         .radius_j = 0.5e-3,
         .pressure_a = 0.0,
         .pressure_b = 0.2e6},
        {.name = "tension_clipped",
         .description = "F = -1 N with d slightly below d0: max(0, .) clips to w0",
         .normal_force = -1.0,
         .opening = -1e-9,
         .radius_i = 0.9e-3,
         .radius_j = 0.9e-3,
         .pressure_a = 3e5,
         .pressure_b = 1e5},
    };
    std::vector<double> force, opening, ri, rj;
    for (const auto& c : setups) {
        force.push_back(c.normal_force);
        opening.push_back(c.opening);
        ri.push_back(c.radius_i);
        rj.push_back(c.radius_j);
    }
    std::vector<double> batch_aperture(setups.size()), batch_conductance(setups.size());
    evaluate_channels({force, opening, ri, rj}, law, fluid, thickness, batch_aperture,
                      batch_conductance);
    Json cases = Json::array();
    for (std::size_t k = 0; k < setups.size(); ++k) {
        const ChannelSetup& c = setups[k];
        const double length = channel_length(c.radius_i, c.radius_j);
        const double f0 = closure_force(length, thickness, law.closure_stress);
        const double w = channel_aperture(c.normal_force, c.opening, law.zero_load_aperture, f0);
        const double conductance = channel_conductance(w, length, thickness, fluid.viscosity);
        const double flow = channel_flow(conductance, c.pressure_a, c.pressure_b);
        const Json inputs = {
            {"normal_force", number(c.normal_force)}, {"opening", number(c.opening)},
            {"radius_i", number(c.radius_i)},         {"radius_j", number(c.radius_j)},
            {"pressure_a", number(c.pressure_a)},     {"pressure_b", number(c.pressure_b)}};
        const Json outputs = {{"length", number(length)},
                              {"closure_force", number(f0)},
                              {"aperture", number(w)},
                              {"conductance", number(conductance)},
                              {"flow_a_to_b", number(flow)},
                              {"batch_aperture", number(batch_aperture[k])},
                              {"batch_conductance", number(batch_conductance[k])}};
        cases.push_back({{"name", c.name},
                         {"description", c.description},
                         {"inputs", inputs},
                         {"outputs", outputs}});
    }
    const Json document = {
        {"description",
         "The channel law (src/fluid/channel_law.hpp, E14-E16): L_p, F0 = sigma_0 L_p t, the "
         "aperture (E15 under compression, E16 otherwise), the cubic-law conductance and "
         "flow of each channel, and the batch evaluate_channels over all cases at once. "
         "Deterministic arithmetic: compared exactly."},
        {"tolerance", exact()},
        {"parameters",
         {{"zero_load_aperture", number(law.zero_load_aperture)},
          {"closure_stress", number(law.closure_stress)},
          {"viscosity", number(fluid.viscosity)},
          {"thickness", number(thickness)}}},
        {"cases", cases}};
    check_against_reference("channel_law.json", document);
}
