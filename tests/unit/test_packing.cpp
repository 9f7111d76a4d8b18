// Tests of the constructive packing (spec section 7, docs/packing.md). Every
// geometric check here is an independent brute-force O(N^2) oracle: it does not use
// the packing's cell grid or its tangency helpers.

#include "core/constants.hpp"
#include "core/random.hpp"
#include "packing/disk_grid.hpp"
#include "packing/packing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <stdexcept>
#include <string>
#include <vector>

using namespace hfdem;

namespace {

constexpr double tol = 1e-9; // the default contact tolerance, m

struct Case {
    const char* name;
    PackingParameters parameters;
};

PackingParameters rectangle(double w, double h, double hole, double r_min, double r_max) {
    PackingParameters p;
    p.shape.outline = SpecimenShape::Outline::rectangle;
    p.shape.width = w;
    p.shape.height = h;
    p.shape.borehole_diameter = hole;
    p.radius_min = r_min;
    p.radius_max = r_max;
    p.contact_tolerance = tol;
    return p;
}

PackingParameters disc(double d, double hole, double r_min, double r_max) {
    PackingParameters p;
    p.shape.outline = SpecimenShape::Outline::disc;
    p.shape.diameter = d;
    p.shape.borehole_diameter = hole;
    p.radius_min = r_min;
    p.radius_max = r_max;
    p.contact_tolerance = tol;
    return p;
}

// Small specimens, a few hundred particles each.
const std::vector<Case>& cases() {
    static const std::vector<Case> all = {
        {"rectangle 30x30 mm", rectangle(30 * mm, 30 * mm, 0.0, 0.5 * mm, 1.0 * mm)},
        {"rectangle 40x30 mm, 8 mm hole", rectangle(40 * mm, 30 * mm, 8 * mm, 0.5 * mm, 1.0 * mm)},
        {"disc 40 mm", disc(40 * mm, 0.0, 0.5 * mm, 1.0 * mm)},
        {"disc 40 mm, 6 mm hole", disc(40 * mm, 6 * mm, 0.5 * mm, 1.0 * mm)},
        {"rectangle 40x40 mm, wide range", rectangle(40 * mm, 40 * mm, 0.0, 0.5 * mm, 2.5 * mm)},
    };
    return all;
}

// Each case packed once for the whole test binary.
const Packing& packed(std::size_t k) {
    static std::vector<Packing> results = [] {
        std::vector<Packing> out;
        for (const Case& c : cases())
            out.push_back(pack_specimen(c.parameters));
        return out;
    }();
    return results[k];
}

// Signed gaps of disk (p, r) to each boundary of the outline, and to the hole
// (infinity when there is none).
std::vector<double> outline_gaps(const SpecimenShape& s, Vec2 p, double r) {
    if (s.outline == SpecimenShape::Outline::rectangle)
        return {p.x - r, s.width - p.x - r, p.y - r, s.height - p.y - r};
    const Vec2 c{0.5 * s.diameter, 0.5 * s.diameter};
    return {0.5 * s.diameter - std::hypot(p.x - c.x, p.y - c.y) - r};
}

double hole_gap(const SpecimenShape& s, Vec2 p, double r) {
    if (s.borehole_diameter == 0.0)
        return INFINITY;
    const Vec2 c = s.outline == SpecimenShape::Outline::rectangle
                       ? Vec2{0.5 * s.width, 0.5 * s.height}
                       : Vec2{0.5 * s.diameter, 0.5 * s.diameter};
    return std::hypot(p.x - c.x, p.y - c.y) - r - 0.5 * s.borehole_diameter;
}

double pair_gap(const Packing& k, std::size_t i, std::size_t j) {
    return std::hypot(k.centres[i].x - k.centres[j].x, k.centres[i].y - k.centres[j].y) -
           k.radii[i] - k.radii[j];
}

} // namespace

// The cell grid against the brute-force oracle: every disk within the reach is visited.
TEST(PackingGrid, VisitsEveryDiskWithinReach) {
    Random random(5);
    const double cell = 2.0;
    DiskGrid grid({0.0, 0.0}, {20.0, 13.0}, cell);
    std::vector<Vec2> points;
    for (int k = 0; k < 500; ++k) {
        points.push_back({random.uniform(0.0, 20.0), random.uniform(0.0, 13.0)});
        grid.insert(k, points.back());
    }
    for (int q = 0; q < 200; ++q) {
        const Vec2 p{random.uniform(-1.0, 21.0), random.uniform(-1.0, 14.0)};
        const double reach = random.uniform(0.0, 2.0 * cell);
        std::vector<int> seen(points.size(), 0);
        grid.visit_near(p, reach, [&](int id) {
            ++seen[static_cast<std::size_t>(id)];
            return true;
        });
        for (std::size_t k = 0; k < points.size(); ++k) {
            EXPECT_LE(seen[k], 1);
            if (norm(points[k] - p) <= reach) {
                EXPECT_EQ(seen[k], 1) << "query " << q << " point " << k;
            }
        }
    }
}

TEST(PackingInvariants, ProducesAFewHundredParticles) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        EXPECT_GT(p.radii.size(), 100u);
        EXPECT_EQ(p.centres.size(), p.radii.size());
        EXPECT_EQ(p.roles.size(), p.radii.size());
    }
}

TEST(PackingInvariants, NoOverlapsBruteForce) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        double worst = INFINITY;
        for (std::size_t i = 0; i < p.radii.size(); ++i)
            for (std::size_t j = i + 1; j < p.radii.size(); ++j)
                worst = std::min(worst, pair_gap(p, i, j));
        EXPECT_GE(worst, -tol);
    }
}

TEST(PackingInvariants, EveryParticleTouchesTwoOthersOrOneAndABoundary) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        const SpecimenShape& s = cases()[k].parameters.shape;
        int lonely = 0;
        for (std::size_t i = 0; i < p.radii.size(); ++i) {
            int disks = 0;
            for (std::size_t j = 0; j < p.radii.size(); ++j)
                if (j != i && pair_gap(p, i, j) < tol)
                    ++disks;
            int walls = 0;
            for (const double g : outline_gaps(s, p.centres[i], p.radii[i]))
                walls += g < tol;
            walls += hole_gap(s, p.centres[i], p.radii[i]) < tol;
            if (!(disks >= 2 || (disks >= 1 && walls >= 1)))
                ++lonely;
        }
        EXPECT_EQ(lonely, 0);
    }
}

TEST(PackingInvariants, InsideTheOutlineAndOutsideTheHole) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        const SpecimenShape& s = cases()[k].parameters.shape;
        for (std::size_t i = 0; i < p.radii.size(); ++i) {
            for (const double g : outline_gaps(s, p.centres[i], p.radii[i]))
                ASSERT_GE(g, -tol) << "particle " << i;
            ASSERT_GE(hole_gap(s, p.centres[i], p.radii[i]), -tol) << "particle " << i;
        }
    }
}

TEST(PackingInvariants, EdgeParticlesTouchTheOutline) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        const SpecimenShape& s = cases()[k].parameters.shape;
        int edges = 0;
        for (std::size_t i = 0; i < p.radii.size(); ++i) {
            if (p.roles[i] != PackingRole::edge)
                continue;
            ++edges;
            const std::vector<double> g = outline_gaps(s, p.centres[i], p.radii[i]);
            EXPECT_LT(*std::min_element(g.begin(), g.end()), tol) << "particle " << i;
        }
        // Roughly one edge particle per 2 r_mean of perimeter.
        const double perimeter = s.outline == SpecimenShape::Outline::rectangle
                                     ? 2.0 * (s.width + s.height)
                                     : pi * s.diameter;
        const double r_mean =
            0.5 * (cases()[k].parameters.radius_min + cases()[k].parameters.radius_max);
        EXPECT_GT(edges, 0.7 * perimeter / (2.0 * r_mean));
    }
}

TEST(PackingInvariants, RadiiWithinRange) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        const PackingParameters& par = cases()[k].parameters;
        for (const double r : p.radii) {
            ASSERT_GE(r, par.radius_min);
            ASSERT_LE(r, par.radius_max);
        }
    }
}

TEST(PackingInvariants, PorosityIsSaneAndMatchesARecomputation) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        const SpecimenShape& s = cases()[k].parameters.shape;
        double solid = 0.0;
        for (const double r : p.radii)
            solid += pi * r * r;
        const double outline = s.outline == SpecimenShape::Outline::rectangle
                                   ? s.width * s.height
                                   : pi * s.diameter * s.diameter / 4.0;
        const double hole = pi * s.borehole_diameter * s.borehole_diameter / 4.0;
        EXPECT_NEAR(p.porosity, 1.0 - solid / (outline - hole), 1e-12);
        EXPECT_GT(p.porosity, 0.08);
        EXPECT_LT(p.porosity, 0.25);
    }
}

// Filling stops only when not even an r_min disk fits: check that no r_min disk fits
// tangent to any pair of close disks, or to a disk and the outline.
TEST(PackingInvariants, NoRoomLeftForAnRminDisk) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        const PackingParameters& par = cases()[k].parameters;
        const SpecimenShape& s = par.shape;
        const double r = par.radius_min;
        const auto fits_clearly = [&](Vec2 q) {
            for (const double g : outline_gaps(s, q, r))
                if (g < 1e-12)
                    return false;
            if (hole_gap(s, q, r) < 1e-12)
                return false;
            for (std::size_t m = 0; m < p.radii.size(); ++m)
                if (std::hypot(q.x - p.centres[m].x, q.y - p.centres[m].y) - r - p.radii[m] < 1e-12)
                    return false;
            return true;
        };
        // Candidate centres: tangent (to within round-off) to disk i and disk j.
        int roomy = 0;
        for (std::size_t i = 0; i < p.radii.size(); ++i) {
            for (std::size_t j = i + 1; j < p.radii.size(); ++j) {
                const Vec2 a = p.centres[i];
                const Vec2 b = p.centres[j];
                const double ra = p.radii[i] + r + 2e-12;
                const double rb = p.radii[j] + r + 2e-12;
                const double d = std::hypot(b.x - a.x, b.y - a.y);
                if (d > ra + rb)
                    continue;
                const double x = (d * d + ra * ra - rb * rb) / (2 * d);
                const double h = std::sqrt(std::max(0.0, ra * ra - x * x));
                const Vec2 u{(b.x - a.x) / d, (b.y - a.y) / d};
                for (const double side : {-1.0, 1.0})
                    roomy += fits_clearly(
                        {a.x + x * u.x - side * h * u.y, a.y + x * u.y + side * h * u.x});
            }
        }
        EXPECT_EQ(roomy, 0);
    }
}

TEST(PackingRing, HandDerivedRingForTheReferenceBorehole) {
    // 20 mm hole, r in [0.5, 2.5] mm: target 1.5 mm, sin(pi/N) = 1.5 / 11.5 gives
    // N = 24.02, so N = 24 and r = 10 sin(pi/24) / (1 - sin(pi/24)) = 1.50121 mm.
    const BoreholeRing a = choose_borehole_ring(10 * mm, 0.5 * mm, 2.5 * mm);
    EXPECT_EQ(a.count, 24);
    EXPECT_NEAR(a.radius, 1.50121 * mm, 1e-8);
    // r in [0.5, 1.0] mm: target 0.75 mm, N = pi / asin(0.75 / 10.75) = 44.98 -> 45.
    const BoreholeRing b = choose_borehole_ring(10 * mm, 0.5 * mm, 1.0 * mm);
    EXPECT_EQ(b.count, 45);
    const double s = std::sin(pi / 45);
    EXPECT_DOUBLE_EQ(b.radius, 10 * mm * s / (1 - s));
}

TEST(PackingRing, FinestRingForTheReferenceBorehole) {
    // 20 mm hole, the smallest radius >= r_min = 0.5 mm: sin(pi/N) = 0.5 / 10.5 gives
    // N = 65.95, so N = 65 (66 disks would be below r_min) and r = 10 sin(pi/65) / (1 -
    // sin(pi/65)) = 0.50766 mm.
    const BoreholeRing a =
        choose_borehole_ring(10 * mm, 0.5 * mm, 2.5 * mm, BoreholeRingSize::min_radius);
    EXPECT_EQ(a.count, 65);
    const double s = std::sin(pi / 65);
    EXPECT_DOUBLE_EQ(a.radius, 10 * mm * s / (1 - s));
    EXPECT_NEAR(a.radius, 0.50766 * mm, 1e-8);
    const double s66 = std::sin(pi / 66);
    EXPECT_LT(10 * mm * s66 / (1 - s66), 0.5 * mm);
}

TEST(PackingRing, RadiusIsTheClosestToMidRange) {
    for (const double hole : {3 * mm, 4 * mm, 10 * mm, 17 * mm}) {
        const BoreholeRing ring = choose_borehole_ring(hole, 0.5 * mm, 1.0 * mm);
        const auto radius = [&](int n) {
            const double s = std::sin(pi / n);
            return hole * s / (1 - s);
        };
        const double target = 0.75 * mm;
        EXPECT_DOUBLE_EQ(ring.radius, radius(ring.count));
        EXPECT_LE(std::abs(ring.radius - target), std::abs(radius(ring.count - 1) - target));
        EXPECT_LE(std::abs(ring.radius - target), std::abs(radius(ring.count + 1) - target));
    }
}

TEST(PackingRing, EqualDisksTouchEachOtherAndTheHoleEnvelope) {
    for (const std::size_t k : {std::size_t{1}, std::size_t{3}}) {
        SCOPED_TRACE(cases()[k].name);
        const Packing& p = packed(k);
        const SpecimenShape& s = cases()[k].parameters.shape;
        std::vector<std::size_t> ring;
        for (std::size_t i = 0; i < p.radii.size(); ++i)
            if (p.roles[i] == PackingRole::borehole_ring)
                ring.push_back(i);
        ASSERT_EQ(static_cast<int>(ring.size()), p.borehole_ring_count);
        ASSERT_GE(ring.size(), 3u);
        const double n = static_cast<double>(ring.size());
        const double rr = p.borehole_ring_radius;
        const double hole_r = 0.5 * s.borehole_diameter;
        EXPECT_NEAR(std::sin(pi / n), rr / (hole_r + rr), 1e-14);
        for (std::size_t a = 0; a < ring.size(); ++a) {
            const std::size_t i = ring[a];
            EXPECT_EQ(p.radii[i], rr);
            EXPECT_NEAR(hole_gap(s, p.centres[i], p.radii[i]), 0.0, tol); // on the envelope
            int neighbours = 0;
            for (const std::size_t j : ring)
                neighbours += j != i && std::abs(pair_gap(p, i, j)) < tol;
            EXPECT_EQ(neighbours, 2) << "ring particle " << a;
        }
    }
}

TEST(PackingDeterminism, SameSeedGivesABitIdenticalSpecimen) {
    for (std::size_t k = 0; k < cases().size(); ++k) {
        SCOPED_TRACE(cases()[k].name);
        const Packing again = pack_specimen(cases()[k].parameters);
        const Packing& p = packed(k);
        ASSERT_EQ(again.radii.size(), p.radii.size());
        for (std::size_t i = 0; i < p.radii.size(); ++i) {
            ASSERT_EQ(again.radii[i], p.radii[i]);
            ASSERT_EQ(again.centres[i], p.centres[i]);
            ASSERT_EQ(again.roles[i], p.roles[i]);
        }
        EXPECT_EQ(again.porosity, p.porosity);
    }
}

TEST(PackingDeterminism, AnotherSeedGivesAnotherSpecimen) {
    PackingParameters par = cases()[0].parameters;
    par.seed = 2;
    const Packing other = pack_specimen(par);
    const Packing& p = packed(0);
    bool differs = other.radii.size() != p.radii.size();
    for (std::size_t i = 0; !differs && i < p.radii.size(); ++i)
        differs = other.radii[i] != p.radii[i] || !(other.centres[i] == p.centres[i]);
    EXPECT_TRUE(differs);
}

namespace {
void expect_rejected(const PackingParameters& par, const std::string& words) {
    try {
        pack_specimen(par);
        ADD_FAILURE() << "accepted; expected an error mentioning '" << words << "'";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
}
} // namespace

TEST(PackingValidation, RejectsBadRadii) {
    expect_rejected(rectangle(30 * mm, 30 * mm, 0, 1.0 * mm, 1.0 * mm),
                    "radius_min (0.001 m) must be smaller than radius_max (0.001 m)");
    expect_rejected(rectangle(30 * mm, 30 * mm, 0, 1.5 * mm, 1.0 * mm), "must be smaller than");
    expect_rejected(rectangle(30 * mm, 30 * mm, 0, 0.0, 1.0 * mm), "radius_min must be positive");
    expect_rejected(rectangle(30 * mm, 30 * mm, 0, 0.5 * mm, 4.0 * mm),
                    "radius_max (0.004 m) is too large for the specimen");
    expect_rejected(disc(20 * mm, 0, 0.5 * mm, 3.0 * mm), "too large for the specimen");
}

TEST(PackingValidation, RejectsABoreholeLargerThanTheSpecimen) {
    expect_rejected(rectangle(30 * mm, 30 * mm, 30 * mm, 0.5 * mm, 1.0 * mm),
                    "must be smaller than the specimen");
    expect_rejected(disc(40 * mm, 50 * mm, 0.5 * mm, 1.0 * mm),
                    "must be smaller than the specimen");
    // Smaller than the specimen but leaving no room between the ring and the edges.
    expect_rejected(rectangle(30 * mm, 30 * mm, 24 * mm, 0.5 * mm, 1.0 * mm),
                    "is too large for the specimen");
    expect_rejected(rectangle(30 * mm, 30 * mm, -1 * mm, 0.5 * mm, 1.0 * mm),
                    "borehole_diameter must be zero");
}

TEST(PackingValidation, RejectsBadShapesAndTolerances) {
    expect_rejected(rectangle(0.0, 30 * mm, 0, 0.5 * mm, 1.0 * mm), "width and height");
    expect_rejected(disc(0.0, 0, 0.5 * mm, 1.0 * mm), "diameter must be positive");
    PackingParameters par = rectangle(30 * mm, 30 * mm, 0, 0.5 * mm, 1.0 * mm);
    par.contact_tolerance = 0.0;
    expect_rejected(par, "contact_tolerance");
    par.contact_tolerance = 0.1 * mm;
    expect_rejected(par, "contact_tolerance");
    EXPECT_THROW(choose_borehole_ring(0.01 * mm, 0.5 * mm, 1.0 * mm), std::invalid_argument);
}

// The reference specimens of spec section 7, seeds 1-3 (a few seconds, Release).
// Run: ./build/hfdem_unit_tests --gtest_also_run_disabled_tests
//        --gtest_filter='PackingReference.*'
TEST(PackingReference, DISABLED_ReferencePackingReport) {
    struct Model {
        const char* name;
        double r_min;
        double r_max;
    };
    for (const Model m : {Model{"A", 0.5 * mm, 2.5 * mm}, Model{"B", 0.5 * mm, 1.0 * mm}}) {
        for (const std::uint64_t seed : {1u, 2u, 3u}) {
            PackingParameters par = rectangle(200 * mm, 200 * mm, 20 * mm, m.r_min, m.r_max);
            par.seed = seed;
            const auto t0 = std::chrono::steady_clock::now();
            const Packing p = pack_specimen(par);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::vector<double> r = p.radii;
            std::sort(r.begin(), r.end());
            double r2 = 0.0;
            for (const double x : r)
                r2 += x * x;
            const auto q = [&](double f) {
                return r[static_cast<std::size_t>(f * static_cast<double>(r.size() - 1))] / mm;
            };
            std::size_t edge = 0;
            for (const PackingRole role : p.roles)
                edge += role == PackingRole::edge;
            std::printf("model %s seed %llu: N %zu (edge %zu, ring %d x %.4f mm), porosity %.4f, "
                        "mean r^2 %.4f mm^2, r quartiles min/25/50/75/max %.3f/%.3f/%.3f/%.3f/"
                        "%.3f mm, %.3f s; fill as drawn %d, shrunk %d; chains closed %d, gaps %d\n",
                        m.name, static_cast<unsigned long long>(seed), r.size(), edge,
                        p.borehole_ring_count, p.borehole_ring_radius / mm, p.porosity,
                        r2 / static_cast<double>(r.size()) / (mm * mm), q(0), q(0.25), q(0.5),
                        q(0.75), q(1), seconds, p.statistics.interior_as_drawn,
                        p.statistics.interior_shrunk, p.statistics.chains_closed,
                        p.statistics.chains_with_gap);
        }
    }
}
