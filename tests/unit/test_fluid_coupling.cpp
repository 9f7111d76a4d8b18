// The fluid forces of the coupling (spec section 9, E19 and E20) on hand-built
// patches of bonded particles: every expected force is derived here from the
// positions, the domains' pressures and the channel law, never from the coupling's
// corner records.

#include "core/vec2.hpp"
#include "fluid/channel_law.hpp"
#include "fluid/fluid_coupling.hpp"
#include "model/bonds.hpp"
#include "model/contacts.hpp"
#include "model/particles.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <vector>

using namespace hfdem;

namespace {

constexpr double thickness = 1.0;
constexpr double density = 2620.0;

std::size_t at(std::int32_t i) {
    return static_cast<std::size_t>(i);
}

Vec2 unit(Vec2 v) {
    return v / norm(v);
}

// R(x, y) = (y, -x) of E19.
Vec2 rotate_clockwise(Vec2 v) {
    return {v.y, -v.x};
}

// A patch of bonded particles with its hand-known triangular domains.
struct Patch {
    Particles particles;
    Bonds bonds;
    Contacts contacts;
    std::vector<std::array<std::int32_t, 3>> triangles; // counter-clockwise
    double width = 10e-3;
    double height = 10e-3;

    std::int32_t add(Vec2 x, double r) {
        return static_cast<std::int32_t>(particles.add(x, r, density, thickness));
    }
    // Bonded at the current distance, carrying the compressive spring force `force`.
    void bond(std::int32_t i, std::int32_t j, double force) {
        Bond b;
        b.i = i;
        b.j = j;
        b.rest_distance = norm(particles.position[at(j)] - particles.position[at(i)]);
        b.normal_force = force;
        bonds.push_back(b);
    }
    void triangle(std::int32_t a, std::int32_t b, std::int32_t c) {
        const Vec2 xa = particles.position[at(a)], xb = particles.position[at(b)],
                   xc = particles.position[at(c)];
        if (cross(xb - xa, xc - xa) > 0.0)
            triangles.push_back({a, b, c});
        else
            triangles.push_back({a, c, b});
    }
    Vec2 centroid(std::size_t t) const {
        const auto& tri = triangles[t];
        return (particles.position[at(tri[0])] + particles.position[at(tri[1])] +
                particles.position[at(tri[2])]) /
               3.0;
    }
};

// The triangular lattice patch of "radius" 2 (19 particles of radius r, spacing 2 r,
// 42 bonds, 24 triangles) centred in the 10 x 10 mm outline: the 7 inner particles
// are surrounded by domains on all sides.
Patch hexagonal_patch(double r, double force) {
    Patch p;
    const Vec2 centre{5e-3, 5e-3};
    const Vec2 a1{2.0 * r, 0.0}, a2{r, std::sqrt(3.0) * r};
    std::vector<std::array<int, 2>> index;
    for (int i = -2; i <= 2; ++i)
        for (int j = -2; j <= 2; ++j)
            if (std::abs(i + j) <= 2) {
                p.add(centre + static_cast<double>(i) * a1 + static_cast<double>(j) * a2, r);
                index.push_back({i, j});
            }
    const auto n = static_cast<std::int32_t>(index.size());
    const auto neighbours = [&](std::int32_t u, std::int32_t v) {
        const int di = index[at(v)][0] - index[at(u)][0], dj = index[at(v)][1] - index[at(u)][1];
        return (di == 1 && dj == 0) || (di == 0 && dj == 1) || (di == -1 && dj == 1) ||
               (di == -1 && dj == 0) || (di == 0 && dj == -1) || (di == 1 && dj == -1);
    };
    for (std::int32_t u = 0; u < n; ++u)
        for (std::int32_t v = u + 1; v < n; ++v)
            if (neighbours(u, v))
                p.bond(u, v, force);
    for (std::int32_t u = 0; u < n; ++u)
        for (std::int32_t v = u + 1; v < n; ++v)
            for (std::int32_t w = v + 1; w < n; ++w)
                if (neighbours(u, v) && neighbours(v, w) && neighbours(u, w))
                    p.triangle(u, v, w);
    return p;
}

// Two triangles sharing the channel end_i -> end_j (particle 0 -> 1, along +x): the
// upper one (with particle 2) on its +s side, the lower one (particle 3) on its -s side.
constexpr std::int32_t end_i = 0, end_j = 1, top = 2, bottom = 3;
constexpr double radius_i = 1.0e-3, radius_j = 0.8e-3, radius_k = 0.9e-3;
Patch rhombus(double force) {
    Patch p;
    p.add({4.0e-3, 5.0e-3}, radius_i);
    p.add({5.8e-3, 5.0e-3}, radius_j);
    p.add({5.0e-3, 6.6e-3}, radius_k);
    p.add({4.9e-3, 3.4e-3}, radius_k);
    p.bond(end_i, end_j, force);
    p.bond(end_i, top, force);
    p.bond(end_j, top, force);
    p.bond(end_i, bottom, force);
    p.bond(end_j, bottom, force);
    p.triangle(end_i, end_j, top);
    p.triangle(end_i, end_j, bottom);
    return p;
}

// Sealed sides, the default channel law and fluid.
FluidParameters sealed_parameters() {
    FluidParameters params;
    for (FluidBoundary& side : params.boundaries)
        side = {FluidBoundaryKind::no_flow, 0.0};
    return params;
}

// The pressure of each hand-known triangle, found through the domain containing its
// centroid.
std::vector<double> triangle_pressures(const Patch& p, const FluidCoupling& fluid) {
    std::vector<double> pressure;
    for (std::size_t t = 0; t < p.triangles.size(); ++t) {
        const std::int32_t d = fluid.network().locate(p.centroid(t), p.particles.position);
        EXPECT_GE(d, 0) << "triangle " << t;
        pressure.push_back(d >= 0 ? fluid.inventory().pressure[at(d)] : 0.0);
    }
    return pressure;
}

// E19 summed over the corners of the hand-known triangles: at vertex x of a
// counter-clockwise triangle (x, next, prev) the arc inside runs counter-clockwise
// from e_a = unit(x_next - x) to e_b = unit(x_prev - x): f = P r t R(e_a - e_b).
std::vector<Vec2> hand_pressure_forces(const Patch& p, const std::vector<double>& pressure) {
    std::vector<Vec2> f(p.particles.size());
    const auto& x = p.particles.position;
    for (std::size_t t = 0; t < p.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            const std::int32_t v = p.triangles[t][at(k)];
            const std::int32_t next = p.triangles[t][at((k + 1) % 3)];
            const std::int32_t prev = p.triangles[t][at((k + 2) % 3)];
            const Vec2 e_a = unit(x[at(next)] - x[at(v)]);
            const Vec2 e_b = unit(x[at(prev)] - x[at(v)]);
            f[at(v)] +=
                (pressure[t] * p.particles.radius[at(v)] * thickness) * rotate_clockwise(e_a - e_b);
        }
    return f;
}

// E15 by hand: w = w0 F0 / (F + F0), F0 = sigma_0 L_p t, L_p = 4 r_i r_j / (r_i + r_j).
double hand_aperture(double force, double ri, double rj, const ChannelLawParameters& law) {
    const double f0 = law.closure_stress * 4.0 * ri * rj / (ri + rj) * thickness;
    return law.zero_load_aperture * f0 / (force + f0);
}

// The nearest side of the outline to `m` (ties: left, right, bottom, top), as the
// network's outer-boundary rule says (docs/fluid-network.md).
WallSide nearest(Vec2 m, double width, double height) {
    const std::array<double, 4> distance = {m.x, width - m.x, m.y, height - m.y};
    std::size_t best = 0;
    for (std::size_t k = 1; k < 4; ++k)
        if (distance[k] < distance[best])
            best = k;
    return static_cast<WallSide>(best);
}

// E20 by hand on every channel: with the +s side left of i -> j (s = z x n,
// n = unit(x_j - x_i)) and P+, P- the pressures there, f = (w/2)(P+ - P-) t; both
// particles get -f s, the moments -r_i f and +r_j f. A rim channel has the outside on
// one side: the reservoir of the nearest side at its pressure when it is fixed, none
// (no flow, no drag) when it is sealed.
void add_hand_drag(const Patch& p, const std::vector<double>& pressure, double force,
                   const ChannelLawParameters& law, const FluidBoundaries& sides,
                   std::vector<Vec2>& f, std::vector<double>& moment) {
    const auto& x = p.particles.position;
    for (const Bond& b : p.bonds) {
        int plus = -1, minus = -1;
        for (std::size_t t = 0; t < p.triangles.size(); ++t) {
            const auto& tri = p.triangles[t];
            int shared = 0;
            std::int32_t third = -1;
            for (const std::int32_t v : tri) {
                if (v == b.i || v == b.j)
                    ++shared;
                else
                    third = v;
            }
            if (shared != 2)
                continue;
            if (cross(x[at(b.j)] - x[at(b.i)], x[at(third)] - x[at(b.i)]) > 0.0)
                plus = static_cast<int>(t);
            else
                minus = static_cast<int>(t);
        }
        double p_plus = plus >= 0 ? pressure[at(plus)] : 0.0;
        double p_minus = minus >= 0 ? pressure[at(minus)] : 0.0;
        if (plus < 0 || minus < 0) {
            const WallSide side = nearest(0.5 * (x[at(b.i)] + x[at(b.j)]), p.width, p.height);
            const FluidBoundary& outside = sides[static_cast<std::size_t>(side)];
            if (outside.kind == FluidBoundaryKind::no_flow)
                continue;
            (plus < 0 ? p_plus : p_minus) = outside.pressure;
        }
        const double ri = p.particles.radius[at(b.i)], rj = p.particles.radius[at(b.j)];
        const double w = hand_aperture(force, ri, rj, law);
        const double fc = 0.5 * w * (p_plus - p_minus) * thickness;
        const Vec2 n = unit(x[at(b.j)] - x[at(b.i)]);
        const Vec2 s{-n.y, n.x};
        f[at(b.i)] -= fc * s;
        f[at(b.j)] -= fc * s;
        moment[at(b.i)] -= ri * fc;
        moment[at(b.j)] += rj * fc;
    }
}

// Saturates every domain at 0 Pa, then moves the particles (compressing the domains:
// E17 gives them pressure) and runs one fluid step so short that the flows move
// nothing measurable; the forces are those of the domains' pressures after it.
void pressurise(FluidCoupling& fluid, Patch& p, const std::vector<Vec2>& moved,
                const FluidParameters& params = sealed_parameters()) {
    fluid.start(params, p.particles, p.bonds, p.contacts, {}, p.width, p.height, thickness);
    fluid.saturate_all();
    p.particles.position = moved;
    fluid.step(p.particles, p.bonds, p.contacts, 1e-12);
}

} // namespace

// A closed patch of domains at one pressure: the inner particles, surrounded by
// domains, feel no net force; the rim particles feel E19 of their inner arcs only.
TEST(FluidCoupling, UniformPressureGivesNoNetForceInsideAndE19OnTheRim) {
    const double r = 1e-3;
    const double force = 50.0;
    Patch p = hexagonal_patch(r, force);
    ASSERT_EQ(p.particles.size(), 19u);
    ASSERT_EQ(p.bonds.size(), 42u);
    ASSERT_EQ(p.triangles.size(), 24u);

    // Shrink the patch about its centre by 2e-4: every triangle loses 4e-4 of its area,
    // a fifth of its pore space (phi = 0.002), P = K_f 4e-4 / (1 - 4e-4) ~ 0.8 MPa.
    const Vec2 centre{5e-3, 5e-3};
    std::vector<Vec2> moved = p.particles.position;
    for (Vec2& x : moved)
        x = centre + (1.0 - 2e-4) * (x - centre);
    FluidCoupling fluid;
    pressurise(fluid, p, moved);
    ASSERT_EQ(fluid.network().domain_count(), 24);

    const std::vector<double> pressure = triangle_pressures(p, fluid);
    const double k_f = fluid.parameters().fluid.bulk_modulus;
    for (const double pt : pressure)
        EXPECT_NEAR(pt, k_f * 4e-4, 0.01 * k_f * 4e-4);
    std::vector<Vec2> expected = hand_pressure_forces(p, pressure);
    std::vector<double> moment(p.particles.size(), 0.0);
    add_hand_drag(p, pressure, force, fluid.parameters().channel, fluid.parameters().boundaries,
                  expected, moment);

    const double scale = pressure[0] * r * thickness; // P r t, ~800 N
    int inner = 0;
    for (std::size_t v = 0; v < p.particles.size(); ++v) {
        const Vec2 f = fluid.fluid_force()[v];
        EXPECT_NEAR(f.x, expected[v].x, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(f.y, expected[v].y, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(fluid.fluid_moment()[v], moment[v], 1e-12 * scale * r) << "particle " << v;
        if (norm(p.particles.position[v] - centre) < 2.5 * r) {
            // Surrounded by six domains at the same pressure, which agree to the rounding
            // of K_f (V_f - V_p) / V_r (~1e-12): measured |f| <= 5e-12 P r t.
            ++inner;
            EXPECT_LT(norm(f), 1e-10 * scale) << "inner particle " << v;
        } else {
            // A rim particle: its inner arcs only, pushed outwards, 2 P r t sin(beta)
            // summed over its corners (E19) is of the order of P r t.
            EXPECT_GT(norm(expected[v]), 0.5 * scale) << "rim particle " << v;
            EXPECT_GT(dot(expected[v], p.particles.position[v] - centre), 0.0);
        }
    }
    EXPECT_EQ(inner, 7);
}

// Distinct pressures in every domain: the net force on each particle is E19 over its
// corners plus E20 of its channels between domains at different pressures.
TEST(FluidCoupling, NetForceIsE19OverTheCornersPlusE20OfTheChannels) {
    const double r = 1e-3;
    const double force = 30.0;
    Patch p = hexagonal_patch(r, force);
    const Vec2 centre{5e-3, 5e-3};
    std::vector<Vec2> moved = p.particles.position;
    // A uniform shrink (~0.8 MPa) and a small shear of the inner particles, so that
    // every triangle has its own pressure.
    for (std::size_t v = 0; v < moved.size(); ++v) {
        Vec2& x = moved[v];
        x = centre + (1.0 - 2e-4) * (x - centre);
        if (norm(p.particles.position[v] - centre) < 2.5 * r)
            x += Vec2{1.5e-8 * static_cast<double>(v % 3), -1.0e-8 * static_cast<double>(v % 2)};
    }
    FluidCoupling fluid;
    pressurise(fluid, p, moved);

    const std::vector<double> pressure = triangle_pressures(p, fluid);
    double low = pressure[0], high = pressure[0];
    for (const double pt : pressure) {
        low = std::min(low, pt);
        high = std::max(high, pt);
    }
    EXPECT_GT(high - low, 0.01 * high); // the pressures do differ
    EXPECT_GT(low, 0.0);

    std::vector<Vec2> expected = hand_pressure_forces(p, pressure);
    std::vector<double> moment(p.particles.size(), 0.0);
    add_hand_drag(p, pressure, force, fluid.parameters().channel, fluid.parameters().boundaries,
                  expected, moment);
    const double scale = high * r * thickness;
    double largest_moment = 0.0;
    for (std::size_t v = 0; v < p.particles.size(); ++v) {
        EXPECT_NEAR(fluid.fluid_force()[v].x, expected[v].x, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(fluid.fluid_force()[v].y, expected[v].y, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(fluid.fluid_moment()[v], moment[v], 1e-12 * std::abs(moment[v]) + 1e-18)
            << "particle " << v;
        largest_moment = std::max(largest_moment, std::abs(moment[v]));
    }
    EXPECT_GT(largest_moment, 0.0);
}

// E20 alone: two triangles (a rhombus) sharing the channel i -> j, one compressed.
// The drag on i and on j is -(w/2)(P+ - P-) t s, the moments -r_i f and +r_j f (spec
// section 9); the rim channels face sealed sides and carry no drag.
TEST(FluidCoupling, DragAcrossOneChannelIsE20OnBothParticlesWithMoments) {
    const double force = 120.0;
    Patch p = rhombus(force);
    const double ri = radius_i, rj = radius_j;

    // Push the top particle towards the channel: only the upper triangle is compressed.
    std::vector<Vec2> moved = p.particles.position;
    moved[at(top)] += Vec2{0.0, -4e-7};
    FluidCoupling fluid;
    pressurise(fluid, p, moved);
    ASSERT_EQ(fluid.network().domain_count(), 2);

    const std::vector<double> pressure = triangle_pressures(p, fluid);
    const double p_plus = pressure[0], p_minus = pressure[1];
    EXPECT_GT(p_plus, 1e5);
    EXPECT_LT(p_minus, 1e-3 * p_plus);

    // The channel's aperture is E15 of its bond force.
    const ChannelLawParameters& law = fluid.parameters().channel;
    const double w = hand_aperture(force, ri, rj, law);
    ASSERT_EQ(fluid.channel_sources()[0], (ChannelSource{0, false}));
    EXPECT_NEAR(fluid.aperture()[0], w, 1e-15 * w);

    const double f = 0.5 * w * (p_plus - p_minus) * thickness;
    const Vec2 s{0.0, 1.0}; // z x n with n = +x
    const std::vector<Vec2> e19 = hand_pressure_forces(p, pressure);
    const double scale = p_plus * ri * thickness;
    for (const std::int32_t v : {end_i, end_j}) {
        const Vec2 drag = fluid.fluid_force()[at(v)] - e19[at(v)];
        EXPECT_NEAR(drag.x, 0.0, 1e-12 * scale) << v;
        EXPECT_NEAR(drag.y, -f * s.y, 1e-11 * f) << v;
    }
    for (const std::int32_t v : {top, bottom}) {
        EXPECT_NEAR(fluid.fluid_force()[at(v)].x, e19[at(v)].x, 1e-12 * scale) << v;
        EXPECT_NEAR(fluid.fluid_force()[at(v)].y, e19[at(v)].y, 1e-12 * scale) << v;
        EXPECT_EQ(fluid.fluid_moment()[at(v)], 0.0) << v;
    }
    EXPECT_NEAR(fluid.fluid_moment()[at(end_i)], -ri * f, 1e-12 * ri * f);
    EXPECT_NEAR(fluid.fluid_moment()[at(end_j)], +rj * f, 1e-12 * rj * f);
}

// A bond breaks and its pair separates past g_s: the two triangles beside it merge
// into one domain (a topology change through the coupling) and the forces are again
// E19 of the domains by hand plus E20 of the remaining channels.
TEST(FluidCoupling, ForcesAfterAMergeAreE19OfTheMergedDomainPlusE20) {
    const double r = 1e-3;
    const double force = 40.0;
    Patch p = hexagonal_patch(r, force);
    const Vec2 centre{5e-3, 5e-3};
    // The bond from the centre particle to its neighbour on +x.
    std::int32_t middle = -1, east = -1;
    for (std::size_t v = 0; v < p.particles.size(); ++v) {
        const Vec2 d = p.particles.position[v] - centre;
        if (norm(d) < 0.1 * r)
            middle = static_cast<std::int32_t>(v);
        else if (norm(d - Vec2{2.0 * r, 0.0}) < 0.1 * r)
            east = static_cast<std::int32_t>(v);
    }
    ASSERT_GE(middle, 0);
    ASSERT_GE(east, 0);
    std::size_t broken = p.bonds.size();
    for (std::size_t k = 0; k < p.bonds.size(); ++k)
        if ((p.bonds[k].i == middle && p.bonds[k].j == east) ||
            (p.bonds[k].i == east && p.bonds[k].j == middle))
            broken = k;
    ASSERT_LT(broken, p.bonds.size());

    FluidParameters params = sealed_parameters();
    params.separation_limit = 1e-7;
    FluidCoupling fluid;
    fluid.start(params, p.particles, p.bonds, p.contacts, {}, p.width, p.height, thickness);
    fluid.saturate_all();
    ASSERT_EQ(fluid.network().domain_count(), 24);

    // Shrink by 2e-4 (an overlap of 4e-7 m at every pair), break the bond and move
    // its east particle out until the gap is 2e-7 m > g_s.
    for (Vec2& x : p.particles.position)
        x = centre + (1.0 - 2e-4) * (x - centre);
    p.bonds[broken].intact = false;
    p.bonds[broken].normal_force = 0.0;
    p.particles.position[at(east)] += Vec2{6e-7, 0.0};
    fluid.step(p.particles, p.bonds, p.contacts, 1e-12);
    ASSERT_EQ(fluid.statistics().topology_changes, 1);
    ASSERT_EQ(fluid.network().domain_count(), 23);
    EXPECT_FALSE(p.bonds[broken].adjoining);

    const std::vector<double> pressure = triangle_pressures(p, fluid);
    std::vector<Vec2> expected = hand_pressure_forces(p, pressure);
    std::vector<double> moment(p.particles.size(), 0.0);
    Patch intact = p; // the channels that remain: the broken pair is none
    intact.bonds.erase(intact.bonds.begin() + static_cast<std::ptrdiff_t>(broken));
    add_hand_drag(intact, pressure, force, fluid.parameters().channel,
                  fluid.parameters().boundaries, expected, moment);
    const double scale = 1e6 * r * thickness;
    for (std::size_t v = 0; v < p.particles.size(); ++v) {
        EXPECT_NEAR(fluid.fluid_force()[v].x, expected[v].x, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(fluid.fluid_force()[v].y, expected[v].y, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(fluid.fluid_moment()[v], moment[v], 1e-12 * scale * r) << "particle " << v;
    }
}

// A rim channel facing a fixed-pressure side joins its domain to that side's
// reservoir (the nearest side of its midpoint): E20 with the reservoir's pressure on
// the outer side. The rhombus's upper channels face the top side, held at 0.3 MPa;
// its lower ones face the sealed bottom and take no drag.
TEST(FluidCoupling, FixedPressureSideDragsItsBoundaryChannels) {
    const double force = 80.0;
    Patch p = rhombus(force);
    ASSERT_EQ(nearest(0.5 * (p.particles.position[at(end_i)] + p.particles.position[at(top)]),
                      p.width, p.height),
              WallSide::top);
    ASSERT_EQ(nearest(0.5 * (p.particles.position[at(end_j)] + p.particles.position[at(top)]),
                      p.width, p.height),
              WallSide::top);
    FluidParameters params = sealed_parameters();
    params.boundaries[static_cast<std::size_t>(WallSide::top)] = {FluidBoundaryKind::fixed_pressure,
                                                                  0.3e6};
    std::vector<Vec2> moved = p.particles.position;
    moved[at(top)] += Vec2{0.0, -4e-7}; // the upper triangle at ~0.5 MPa
    FluidCoupling fluid;
    pressurise(fluid, p, moved, params);

    const std::vector<double> pressure = triangle_pressures(p, fluid);
    EXPECT_GT(pressure[0], 0.4e6);
    std::vector<Vec2> expected = hand_pressure_forces(p, pressure);
    std::vector<double> moment(p.particles.size(), 0.0);
    add_hand_drag(p, pressure, force, fluid.parameters().channel, fluid.parameters().boundaries,
                  expected, moment);
    EXPECT_NE(moment[at(top)], 0.0); // the top particle is dragged by its two channels
    EXPECT_EQ(moment[at(bottom)], 0.0);
    const double scale = pressure[0] * radius_i * thickness;
    for (std::size_t v = 0; v < p.particles.size(); ++v) {
        EXPECT_NEAR(fluid.fluid_force()[v].x, expected[v].x, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(fluid.fluid_force()[v].y, expected[v].y, 1e-12 * scale) << "particle " << v;
        EXPECT_NEAR(fluid.fluid_moment()[v], moment[v], 1e-12 * std::abs(moment[v]) + 1e-18)
            << "particle " << v;
    }
}
