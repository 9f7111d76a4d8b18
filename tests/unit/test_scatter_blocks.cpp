// The fused bond loop (evaluate_pairs_scattered, mechanics/pair_loop.hpp) and its blocks
// (mechanics/scatter_blocks.hpp) against the reference they replace: the plain loop and
// the gather of every particle through the Incidence table. The sums must be the same
// bits for any number of blocks and threads.

#include "mechanics/incidence.hpp"
#include "mechanics/pair_loop.hpp"
#include "mechanics/scatter_blocks.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <gtest/gtest.h>
#include <iterator>
#include <omp.h>
#include <random>
#include <vector>

using namespace hfdem;

namespace {

// For every record k the loop forms the relative kinematics of its particles (spec
// section 1), writes the law's forces to forces[k] and, when `dashpots` is not null (the
// pairwise-implicit scheme), lets the law write its deferred dashpots to dashpots[k]
// (cleared for a separated pair). Records whose evaluation reports an event are appended
// to (*events_by_thread)[thread] (one list per OpenMP thread, sized by the caller; null
// for a law that reports none), each thread's in record order over its static chunk, so
// the engine can merge them in a fixed order. Records are independent, so the results
// do not depend on the threads. The engine ran this loop, then a gather through the
// Incidence table, before the fused one (mechanics/pair_loop.hpp): here it is the
// reference the fused loop must reproduce bit for bit.
template <class Law>
void evaluate_pairs(const Law& law, const PairLoopParticles& particles,
                    std::span<typename Law::Record> records, PairForce* __restrict forces,
                    DashpotLink* __restrict dashpots,
                    std::vector<std::vector<std::int32_t>>* events_by_thread,
                    std::int64_t parallel_min_items) {
    const auto count = static_cast<std::int64_t>(records.size());
    typename Law::Record* __restrict record_data = records.data();
    const Vec2* __restrict position = particles.position;
    const Vec2* __restrict velocity = particles.velocity;
    const double* __restrict spin = particles.spin;
    const double* __restrict radius = particles.radius;
#pragma omp parallel if (count >= parallel_min_items)
    {
        std::vector<std::int32_t>* events =
            events_by_thread != nullptr
                ? &(*events_by_thread)[static_cast<std::size_t>(omp_get_thread_num())]
                : nullptr;
#pragma omp for schedule(static)
        for (std::int64_t k = 0; k < count; ++k) {
            DashpotLink* link = dashpots != nullptr ? dashpots + k : nullptr;
            const PairOutcome outcome =
                evaluate_record(law, record_data[k], position, velocity, spin, radius, link);
            forces[k] = outcome.force;
            if (outcome.event && events != nullptr)
                events->push_back(static_cast<std::int32_t>(k));
        }
    }
}

struct Record {
    std::int32_t i;
    std::int32_t j;
    double stiffness;
};

// A stand-in law: forces from the kinematics with unequal moments, and an event for
// some records, so that every term of the sum and the event lists are exercised.
struct TestLaw {
    using Record = ::Record;
    static constexpr bool skips_separated = false;
    PairOutcome evaluate(Record& r, const PairKinematics& kin, double ri, double rj,
                         DashpotLink*) const {
        PairOutcome out;
        const double stretch = kin.distance - (ri + rj);
        out.force.force_on_j =
            (-r.stiffness * stretch) * kin.normal + (0.3 * kin.sliding_velocity) * perp(kin.normal);
        out.force.moment_i = ri * kin.sliding_velocity + 0.1 * kin.spin_i;
        out.force.moment_j = rj * kin.sliding_velocity - 0.2 * kin.spin_j;
        out.event = r.stiffness > 1.9;
        return out;
    }
};

struct System {
    std::vector<Vec2> position, velocity;
    std::vector<double> spin, radius;
    std::vector<Record> records;
};

// n particles on a jittered row-by-row lattice, each joined to its near neighbours of
// higher index (like a packing's bonds: i < j, j - i up to about one row).
System make_system(std::size_t n, std::size_t row, unsigned seed) {
    System s;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t p = 0; p < n; ++p) {
        s.position.push_back({static_cast<double>(p % row) + 0.1 * u(rng),
                              static_cast<double>(p / row) + 0.1 * u(rng)});
        s.velocity.push_back({u(rng), u(rng)});
        s.spin.push_back(u(rng));
        s.radius.push_back(0.5 + 0.05 * u(rng));
    }
    for (std::size_t p = 0; p < n; ++p)
        for (std::size_t q = p + 1; q < std::min(n, p + row + 2); ++q)
            if (norm(s.position[q] - s.position[p]) < 1.5)
                s.records.push_back({static_cast<std::int32_t>(p), static_cast<std::int32_t>(q),
                                     1.0 + 1.0 * (0.5 + 0.5 * u(rng))});
    return s;
}

struct Sums {
    std::vector<Vec2> force;
    std::vector<double> moment;
    std::vector<PairForce> pair_forces;
    std::vector<std::int32_t> events;
};

PairLoopParticles view(const System& s) {
    return {s.position.data(), s.velocity.data(), s.spin.data(), s.radius.data()};
}

std::vector<std::int32_t> merged(const std::vector<std::vector<std::int32_t>>& by_thread) {
    std::vector<std::int32_t> all;
    for (const auto& list : by_thread)
        all.insert(all.end(), list.begin(), list.end());
    return all;
}

// The reference: the plain loop, then every particle gathered through the table.
Sums reference(System s) {
    const std::size_t n = s.position.size();
    Incidence table;
    table.build(n, s.records);
    Sums out;
    out.pair_forces.resize(s.records.size());
    std::vector<std::vector<std::int32_t>> events(1);
    omp_set_num_threads(1);
    evaluate_pairs(TestLaw{}, view(s), std::span<Record>(s.records), out.pair_forces.data(),
                   nullptr, &events, 1);
    for (std::size_t p = 0; p < n; ++p) {
        Vec2 force{};
        double moment = 0.0;
        add_incident_forces(table, out.pair_forces.data(), p, force, moment);
        out.force.push_back(force);
        out.moment.push_back(moment);
    }
    out.events = merged(events);
    return out;
}

// The fused loop on `threads` threads with `blocks` blocks, then the halo gathered.
Sums fused(System s, std::size_t blocks, int threads) {
    const std::size_t n = s.position.size();
    Incidence table;
    table.build(n, s.records);
    ScatterBlocks cut;
    cut.build(n, s.records, table, blocks);
    Sums out;
    out.pair_forces.resize(s.records.size());
    out.force.assign(n, Vec2{7.0, 7.0}); // stale values the loop must overwrite
    out.moment.assign(n, 7.0);
    std::vector<std::vector<std::int32_t>> events(static_cast<std::size_t>(threads));
    omp_set_num_threads(threads);
    evaluate_pairs_scattered(TestLaw{}, view(s), std::span<Record>(s.records),
                             out.pair_forces.data(), nullptr, &events, cut,
                             {out.force.data(), out.moment.data()}, 1);
    for (std::size_t b = 0; b < cut.block_count(); ++b)
        for (const std::int32_t q : cut.halo_of(b)) {
            Vec2 force{};
            double moment = 0.0;
            add_incident_forces(table, out.pair_forces.data(), static_cast<std::size_t>(q), force,
                                moment);
            out.force[static_cast<std::size_t>(q)] = force;
            out.moment[static_cast<std::size_t>(q)] = moment;
        }
    out.events = merged(events);
    return out;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

int differences(const Sums& a, const Sums& b) {
    int count = 0;
    for (std::size_t p = 0; p < a.force.size(); ++p)
        count += !same_bits(a.force[p].x, b.force[p].x) + !same_bits(a.force[p].y, b.force[p].y) +
                 !same_bits(a.moment[p], b.moment[p]);
    for (std::size_t k = 0; k < a.pair_forces.size(); ++k)
        count += !same_bits(a.pair_forces[k].force_on_j.x, b.pair_forces[k].force_on_j.x) +
                 !same_bits(a.pair_forces[k].moment_i, b.pair_forces[k].moment_i) +
                 !same_bits(a.pair_forces[k].moment_j, b.pair_forces[k].moment_j);
    return count;
}

class RestoreThreads {
  public:
    RestoreThreads() : saved_(omp_get_max_threads()) {}
    ~RestoreThreads() { omp_set_num_threads(saved_); }
    RestoreThreads(const RestoreThreads&) = delete;
    RestoreThreads& operator=(const RestoreThreads&) = delete;

  private:
    int saved_;
};

} // namespace

TEST(ScatterBlocks, CutsAtANewIAndListsTheParticlesReachedFromAnEarlierBlock) {
    // Records sorted by i, i < j, five particles; derived by hand: two blocks cut at the
    // particle of record 6 * 1 / 2 = 3, which is 1; block 0 = particle 0 with records
    // 0-1, block 1 = particles 1-4 with records 2-5. Particles 1 and 2 are reached as j
    // by records 0 and 1 of block 0: the halo. 3 and 4 are clean (3: as j by 3 and 4,
    // as i by 5; 4: as j by 5).
    const std::vector<Record> records = {{0, 1, 1.0}, {0, 2, 1.0}, {1, 2, 1.0},
                                         {1, 3, 1.0}, {2, 3, 1.0}, {3, 4, 1.0}};
    Incidence table;
    table.build(5, records);
    ScatterBlocks cut;
    cut.build(5, records, table, 2);
    using V = std::vector<std::int32_t>;
    ASSERT_EQ(cut.block_count(), 2u);
    EXPECT_EQ(cut.particle_offsets, (V{0, 1, 5}));
    EXPECT_EQ(cut.record_offsets, (V{0, 2, 6}));
    EXPECT_TRUE(cut.halo_of(0).empty());
    EXPECT_EQ(V(cut.halo_of(1).begin(), cut.halo_of(1).end()), (V{1, 2}));

    // One block: every particle's records are its block's, and sorted by i its records
    // as j come first: no halo.
    cut.build(5, records, table, 1);
    EXPECT_EQ(cut.block_count(), 1u);
    EXPECT_TRUE(cut.halo_of(0).empty());

    // Unsorted: one block whatever was asked; a particle whose record as i comes before
    // one as j (2: as i by record 0, as j by record 1) is halo.
    const std::vector<Record> unsorted = {{2, 3, 1.0}, {0, 2, 1.0}, {0, 1, 1.0}};
    table.build(4, unsorted);
    cut.build(4, unsorted, table, 2);
    EXPECT_EQ(cut.block_count(), 1u);
    EXPECT_EQ(V(cut.halo_of(0).begin(), cut.halo_of(0).end()), (V{2}));
}

TEST(ScatterBlocks, FusedLoopGivesTheGathersBitsOnAnyBlocksAndThreads) {
    const RestoreThreads restore;
    const System s = make_system(2000, 37, 5);
    ASSERT_GT(s.records.size(), 4000u);
    const Sums expected = reference(s);
    ASSERT_FALSE(expected.events.empty());
    for (const std::size_t blocks : {1u, 2u, 3u, 8u})
        for (const int threads : {1, 2, 3}) {
            SCOPED_TRACE(testing::Message() << blocks << " blocks, " << threads << " threads");
            const Sums got = fused(s, blocks, threads);
            EXPECT_EQ(differences(expected, got), 0);
            EXPECT_EQ(got.events, expected.events); // merged in record order
        }

    // The halo is a few rows at each cut, not the particles.
    Incidence table;
    table.build(s.position.size(), s.records);
    ScatterBlocks cut;
    cut.build(s.position.size(), s.records, table, 2);
    EXPECT_LE(cut.halo.size(), 3u * 37u);
}

TEST(ScatterBlocks, UnsortedRecordsStillGiveTheGathersBits) {
    const RestoreThreads restore;
    System s = make_system(500, 17, 9);
    std::mt19937 rng(3);
    std::shuffle(s.records.begin(), s.records.end(), rng);
    const Sums expected = reference(s);
    const Sums got = fused(s, 2, 2);
    EXPECT_EQ(differences(expected, got), 0);
    EXPECT_EQ(got.events, expected.events);
}

TEST(ScatterBlocks, ContactsAddedOntoTheBondSumsGiveTheGathersBits) {
    // The engine's order: the bond loop from zero, then the contact loop onto its sums,
    // each cut into its own blocks, then the union of both halos summed in full (bonds,
    // then contacts, from the tables). Against the full gather of bonds then contacts.
    const RestoreThreads restore;
    const System bonds = make_system(1500, 31, 11);
    // A second list over the same particles: near pairs with other stiffnesses, a stretch
    // of the list removed.
    System contacts = make_system(1500, 31, 12);
    contacts.position = bonds.position;
    contacts.velocity = bonds.velocity;
    contacts.spin = bonds.spin;
    contacts.radius = bonds.radius;
    contacts.records.erase(contacts.records.begin() + 1000, contacts.records.begin() + 2500);
    const std::size_t n = bonds.position.size();
    Incidence bond_table, contact_table;
    bond_table.build(n, bonds.records);
    contact_table.build(n, contacts.records);

    const Sums bond_reference = reference(bonds);
    const Sums contact_reference = reference(contacts);
    std::vector<Vec2> expected_force(n);
    std::vector<double> expected_moment(n);
    for (std::size_t p = 0; p < n; ++p) {
        Vec2 force{};
        double moment = 0.0;
        add_incident_forces(bond_table, bond_reference.pair_forces.data(), p, force, moment);
        add_incident_forces(contact_table, contact_reference.pair_forces.data(), p, force, moment);
        expected_force[p] = force;
        expected_moment[p] = moment;
    }

    for (const std::size_t blocks : {1u, 2u, 3u})
        for (const int threads : {1, 2}) {
            SCOPED_TRACE(testing::Message() << blocks << " blocks, " << threads << " threads");
            System b = bonds, c = contacts;
            ScatterBlocks bond_cut, contact_cut;
            bond_cut.build(n, b.records, bond_table, blocks);
            contact_cut.build(n, c.records, contact_table, blocks + 1);
            std::vector<Vec2> force(n, Vec2{7.0, 7.0});
            std::vector<double> moment(n, 7.0);
            std::vector<PairForce> bond_forces(b.records.size()), contact_forces(c.records.size());
            std::vector<std::vector<std::int32_t>> events(static_cast<std::size_t>(threads));
            omp_set_num_threads(threads);
            evaluate_pairs_scattered(TestLaw{}, view(b), std::span<Record>(b.records),
                                     bond_forces.data(), nullptr, &events, bond_cut,
                                     {force.data(), moment.data(), true}, 1);
            evaluate_pairs_scattered(TestLaw{}, view(c), std::span<Record>(c.records),
                                     contact_forces.data(), nullptr, nullptr, contact_cut,
                                     {force.data(), moment.data(), false}, 1);
            std::vector<std::int32_t> halo;
            std::set_union(bond_cut.halo.begin(), bond_cut.halo.end(), contact_cut.halo.begin(),
                           contact_cut.halo.end(), std::back_inserter(halo));
            for (const std::int32_t q : halo) {
                const auto p = static_cast<std::size_t>(q);
                Vec2 f{};
                double m = 0.0;
                add_incident_forces(bond_table, bond_forces.data(), p, f, m);
                add_incident_forces(contact_table, contact_forces.data(), p, f, m);
                force[p] = f;
                moment[p] = m;
            }
            int count = 0;
            for (std::size_t p = 0; p < n; ++p)
                count += !same_bits(force[p].x, expected_force[p].x) +
                         !same_bits(force[p].y, expected_force[p].y) +
                         !same_bits(moment[p], expected_moment[p]);
            EXPECT_EQ(count, 0);
        }
}
