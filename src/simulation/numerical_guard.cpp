// The numerical health check: one pass over the particles (non-finite fields, kinetic
// energy, distance beyond the active walls), then one over the interactions. Nothing
// is allocated unless a problem is found; only then are the messages built.

#include "simulation/numerical_guard.hpp"

#include "core/constants.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fmt/format.h>

namespace hfdem {

namespace {

bool finite(Vec2 v) {
    return std::isfinite(v.x) && std::isfinite(v.y);
}

bool finite(const PairForce& f) {
    return finite(f.force_on_j) && std::isfinite(f.moment_i) && std::isfinite(f.moment_j);
}

std::string point_mm(Vec2 p) {
    return fmt::format("({:.6g}, {:.6g}) mm", p.x / mm, p.y / mm);
}

// The first non-finite field of particle p, in the order a step computes them
// (force -> velocity -> position), so that the named field is the earliest one hit.
const char* non_finite_particle_field(const Particles& P, std::size_t p) {
    if (!finite(P.force[p]))
        return "force";
    if (!std::isfinite(P.moment[p]))
        return "moment";
    if (!finite(P.velocity[p]))
        return "velocity";
    if (!std::isfinite(P.spin[p]))
        return "spin";
    if (!finite(P.position[p]))
        return "position";
    if (!std::isfinite(P.rotation[p]))
        return "rotation";
    return nullptr;
}

// Where a particle is, for the messages: its position when finite.
std::string particle_where(const Particles& P, std::size_t p, std::int64_t step) {
    if (finite(P.position[p]))
        return fmt::format("particle {} at {}, step {}", p, point_mm(P.position[p]), step);
    return fmt::format("particle {} (position not finite), step {}", p, step);
}

// The time-step part of the likely cause: the ratio of the step to the estimate made
// at set-up when there is one.
std::string time_step_cause(const Simulation& sim) {
    const double dt = sim.time_step();
    const double stable = sim.stable_time_step_estimate();
    if (!(stable > 0.0))
        return fmt::format("the time step {:.4g} s may be too large for the stiffness and "
                           "damping (no stable-step estimate was made at set-up)",
                           dt);
    if (dt > stable)
        return fmt::format("the time step {:.4g} s is too large for the stiffness and damping: "
                           "the stable step is about {:.4g} s ({:.3g} x too large); lower "
                           "time.time_step_s or leave it out",
                           dt, stable, dt / stable);
    return fmt::format("the time step {:.4g} s ({:.3g} x the stable step {:.4g} s estimated at "
                       "set-up) may have become too large for the stiffness and damping, e.g. "
                       "once new contacts formed; lower time.safety_factor or time.time_step_s",
                       dt, dt / stable, stable);
}

Diagnosis interaction_diagnosis(const Simulation& sim, const char* kind, std::size_t index,
                                std::int32_t i, std::int32_t j, std::size_t count) {
    const Particles& P = sim.particles();
    const Vec2 mid =
        0.5 * (P.position[static_cast<std::size_t>(i)] + P.position[static_cast<std::size_t>(j)]);
    Diagnosis d;
    d.what = fmt::format("non-finite {} force", kind);
    d.where = fmt::format("{} {} between particles {} and {}", kind, index, i, j);
    if (finite(mid))
        d.where += fmt::format(" at {}", point_mm(mid));
    d.where += fmt::format(", step {}", sim.step_count());
    if (count > 1)
        d.where += fmt::format(" ({} {}s affected)", count, kind);
    d.likely_cause = time_step_cause(sim);
    return d;
}

// The fluid inventory: a non-finite pressure or volume, or a domain whose apparent
// volume is not positive (its particles crossed a channel).
std::optional<Diagnosis> fluid_diagnosis(const Simulation& sim) {
    const FluidCoupling& fluid = sim.fluid();
    if (!fluid.enabled())
        return std::nullopt;
    const DomainInventory& inv = fluid.inventory();
    for (std::size_t d = 0; d < inv.size(); ++d) {
        const bool finite_state = std::isfinite(inv.pressure[d]) &&
                                  std::isfinite(inv.fluid_volume[d]) &&
                                  std::isfinite(inv.solid_volume[d]);
        if (finite_state && inv.apparent_volume[d] > 0.0 && inv.fluid_volume[d] >= 0.0)
            continue;
        Diagnosis diagnosis;
        diagnosis.what =
            finite_state ? "fluid domain with a non-positive volume" : "non-finite fluid state";
        diagnosis.where = fmt::format(
            "domain {} (pressure {} Pa, fluid volume {} m^3, apparent volume {} m^3), step {}", d,
            inv.pressure[d], inv.fluid_volume[d], inv.apparent_volume[d], sim.step_count());
        diagnosis.likely_cause =
            "the particles around it moved through each other: " + time_step_cause(sim) +
            "; or, with fluid.scheme = \"explicit\", a step above the explicit bound V_r / "
            "(K_f sum C) (use \"implicit\")";
        return diagnosis;
    }
    return std::nullopt;
}

} // namespace

std::string Diagnosis::message() const {
    std::string out = what;
    out += " at ";
    out += where;
    out += ". Likely cause: ";
    out += likely_cause;
    return out;
}

std::optional<Diagnosis> check_numerical_health(const Simulation& sim, const HealthLimits& limits) {
    const Particles& P = sim.particles();
    const Walls& walls = sim.walls();
    const std::size_t n = P.size();
    const std::int64_t step = sim.step_count();

    // The walls first: a wall with a non-finite position makes every distance moot.
    for (WallSide side : all_wall_sides) {
        const Wall& w = walls[side];
        if (w.active && !(std::isfinite(w.position) && std::isfinite(w.inward_velocity) &&
                          std::isfinite(w.normal_force) && std::isfinite(w.shear_force))) {
            Diagnosis d;
            d.what = "non-finite wall state";
            d.where =
                fmt::format("{} wall (position {} m, velocity {} m/s, normal force {} N), "
                            "step {}",
                            wall_name(side), w.position, w.inward_velocity, w.normal_force, step);
            d.likely_cause = time_step_cause(sim) + "; or a servo gain too high for the wall's "
                                                    "contact stiffness (numerics.servo_*)";
            return d;
        }
    }

    // One pass over the particles.
    std::size_t first_bad = n, bad_count = 0;
    double energy = 0.0, fastest_energy = -1.0; // J
    std::size_t fastest = 0;
    double worst_escape = limits.escape_distance; // distance beyond a wall, m
    std::size_t escaped = n, escaped_count = 0;
    WallSide escaped_side = WallSide::left;
    for (std::size_t p = 0; p < n; ++p) {
        const Vec2 x = P.position[p], v = P.velocity[p];
        if (!(finite(x) && finite(v) && finite(P.force[p]) && std::isfinite(P.rotation[p]) &&
              std::isfinite(P.spin[p]) && std::isfinite(P.moment[p]))) {
            if (first_bad == n)
                first_bad = p;
            ++bad_count;
            continue;
        }
        const double e =
            0.5 * P.mass[p] * norm_squared(v) + 0.5 * P.inertia[p] * P.spin[p] * P.spin[p];
        energy += e;
        if (e > fastest_energy) {
            fastest_energy = e;
            fastest = p;
        }
        for (WallSide side : all_wall_sides) {
            const Wall& w = walls[side];
            if (!w.active)
                continue;
            const double beyond = -distance_from_wall(side, w, x); // > 0: centre outside
            if (beyond > limits.escape_distance) {
                ++escaped_count;
                if (beyond > worst_escape) {
                    worst_escape = beyond;
                    escaped = p;
                    escaped_side = side;
                }
            }
        }
    }

    if (first_bad < n) {
        Diagnosis d;
        d.what = fmt::format("non-finite {}", non_finite_particle_field(P, first_bad));
        d.where = particle_where(P, first_bad, step);
        if (bad_count > 1)
            d.where += fmt::format(" ({} particles affected)", bad_count);
        d.likely_cause = time_step_cause(sim);
        return d;
    }

    // The interactions: the records' spring state and the forces of the last step.
    const Bonds& bonds = sim.bonds();
    const auto& bond_forces = sim.bond_forces();
    std::size_t bad_bond = bonds.size(), bad_bonds = 0;
    for (std::size_t k = 0; k < bonds.size(); ++k) {
        const Bond& b = bonds[k];
        const bool ok = std::isfinite(b.normal_force) && std::isfinite(b.shear_force) &&
                        std::isfinite(b.moment) &&
                        (k >= bond_forces.size() || finite(bond_forces[k]));
        if (!ok) {
            if (bad_bond == bonds.size())
                bad_bond = k;
            ++bad_bonds;
        }
    }
    if (bad_bond < bonds.size())
        return interaction_diagnosis(sim, "bond", bad_bond, bonds[bad_bond].i, bonds[bad_bond].j,
                                     bad_bonds);

    const Contacts& contacts = sim.contacts();
    const auto& contact_forces = sim.contact_forces();
    std::size_t bad_contact = contacts.size(), bad_contacts = 0;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
        const Contact& c = contacts[k];
        const bool ok = std::isfinite(c.normal_force) && std::isfinite(c.shear_force) &&
                        (k >= contact_forces.size() || finite(contact_forces[k]));
        if (!ok) {
            if (bad_contact == contacts.size())
                bad_contact = k;
            ++bad_contacts;
        }
    }
    if (bad_contact < contacts.size())
        return interaction_diagnosis(sim, "contact", bad_contact, contacts[bad_contact].i,
                                     contacts[bad_contact].j, bad_contacts);

    const WallContacts& wall_contacts = sim.wall_contacts();
    const auto& wall_forces = sim.wall_contact_forces();
    for (std::size_t k = 0; k < wall_contacts.size(); ++k) {
        const WallContact& c = wall_contacts[k];
        if (std::isfinite(c.normal_force) && std::isfinite(c.shear_force) &&
            (k >= wall_forces.size() || finite(wall_forces[k])))
            continue;
        Diagnosis d;
        d.what = "non-finite wall contact force";
        d.where = fmt::format("{} wall and {}", wall_name(c.side),
                              particle_where(P, static_cast<std::size_t>(c.particle), step));
        d.likely_cause = time_step_cause(sim);
        return d;
    }

    if (auto fluid = fluid_diagnosis(sim))
        return fluid;

    const double dt = sim.time_step();
    if (energy > limits.max_kinetic_energy) {
        const double speed = norm(P.velocity[fastest]);
        Diagnosis d;
        d.what = "runaway kinetic energy";
        d.where =
            fmt::format("{} (the most energetic: {:.4g} m/s, {:.3g} radii per step, "
                        "spin {:.4g} rad/s; {:.4g} J in all, above the limit {:.4g} J)",
                        particle_where(P, fastest, step), speed, speed * dt / P.radius[fastest],
                        P.spin[fastest], energy, limits.max_kinetic_energy);
        d.likely_cause = time_step_cause(sim) + "; or loading that puts energy in faster than the "
                                                "dashpots take it out (loading.strain_rate_per_s)";
        return d;
    }

    if (escaped < n) {
        const Wall& w = walls[escaped_side];
        const double travel = norm(P.velocity[escaped]) * dt / P.radius[escaped];
        Diagnosis d;
        d.what = fmt::format("particle escaped through the {} wall", wall_name(escaped_side));
        d.where = fmt::format("{}, {:.4g} mm beyond the wall at {:.6g} mm (limit {:.4g} mm)",
                              particle_where(P, escaped, step), worst_escape / mm, w.position / mm,
                              limits.escape_distance / mm);
        if (escaped_count > 1)
            d.where += fmt::format(" ({} particle-wall pairs beyond the limit)", escaped_count);
        if (travel > 1.0)
            d.likely_cause = fmt::format("it moves {:.3g} radii per step and jumps through the "
                                         "wall contact between two steps: ",
                                         travel) +
                             time_step_cause(sim);
        else
            d.likely_cause =
                fmt::format("the wall moves at {:.4g} m/s, faster than its contact pushes the "
                            "particles back (the loading rate or servo target), or ",
                            w.inward_velocity) +
                time_step_cause(sim);
        return d;
    }
    return std::nullopt;
}

HealthLimits platen_health_limits(const Simulation& sim) {
    const Particles& P = sim.particles();
    const RockMaterial& rock = sim.parameters().rock;
    double area = 0.0, r_max = 0.0;
    for (std::size_t p = 0; p < P.size(); ++p) {
        area += pi * P.radius[p] * P.radius[p];
        r_max = std::max(r_max, P.radius[p]);
    }
    const double strength = std::max(rock.tensile_strength, rock.shear_strength);
    HealthLimits limits;
    limits.max_kinetic_energy = platen_kinetic_energy_factor * strength * strength /
                                (2.0 * rock.young_modulus) * area * rock.thickness;
    limits.escape_distance = platen_escape_radii * r_max;
    return limits;
}

} // namespace hfdem
