// The checkpoint format (io/checkpoint.hpp) and the simulation's state round trip:
// exact round trips, and every damaged or foreign file refused with its reason.
#include "io/case_config.hpp"
#include "io/checkpoint.hpp"
#include "scenarios/platen_recorder.hpp"
#include "simulation/simulation.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>
#include <stdexcept>
#include <string>

using namespace hfdem;

namespace {

// Six bonded particles in a 3 x 2 block between a fixed bottom platen and a top platen
// moving down, and a loose seventh particle just out of bonding reach of the block
// (a contact record, not a bond).
Simulation small_simulation() {
    const double r = 1e-3;
    Particles p;
    for (int row = 0; row < 2; ++row)
        for (int col = 0; col < 3; ++col)
            p.add({2.0 * r * col, 2.0 * r * row}, r, 2620.0, 1.0);
    p.add({6.0 * r + 0.2 * r, 0.0}, r, 2620.0, 1.0); // gap 0.2 r: a candidate contact
    Walls walls;
    walls[WallSide::bottom].active = true;
    walls[WallSide::bottom].position = -r;
    walls[WallSide::bottom].length = 8.0 * r;
    walls[WallSide::top].active = true;
    walls[WallSide::top].position = 3.0 * r;
    walls[WallSide::top].length = 8.0 * r;
    walls[WallSide::top].control = WallControl::velocity;
    walls[WallSide::top].inward_velocity = 0.5;
    MechanicsParameters parameters;
    parameters.neighbour_skin = 0.5 * r;
    Simulation sim(std::move(p), walls, parameters);
    sim.bond_touching_pairs(0.01 * r);
    sim.set_time_step(0.5 * sim.stable_time_step());
    return sim;
}

// A platen test's recorder with awkward values (signed zero, denormal, infinity).
PlatenRecorder recorder_of() {
    PlatenRecorder recorder;
    recorder.height0 = 4e-3;
    recorder.width0 = 4e-3;
    recorder.loaded_width = 6e-3;
    recorder.gauge_left = {0, 3};
    recorder.gauge_right = {2, 5};
    recorder.gauge_region = {1, 4};
    recorder.gauge_reference = {{2e-3, 0.0}, {2e-3, -0.0}};
    recorder.porosity = 0.2;
    recorder.stable_time_step = 1e-8;
    PlatenSample s;
    s.step = 10;
    s.time = 1e-7;
    s.axial_strain = 1e-4;
    s.lateral_strain = -0.0; // signed zero
    s.platen_force = 123.25;
    s.axial_stress = std::numeric_limits<double>::denorm_min();
    s.cracks_tensile = 3;
    s.cracks_shear = -1;
    s.kinetic_energy = std::numeric_limits<double>::infinity();
    s.intact_bonds = 7;
    s.gauge_axial_strain = 5e-5;
    s.gauge_lateral_strain = -std::numeric_limits<double>::denorm_min();
    recorder.samples = {PlatenSample{}, s};
    recorder.peak = {2.5e6, 1, 1e-7};
    recorder.stop_reason = "stress fell";
    recorder.peak_state = small_simulation().state();
    recorder.peak_state.step = 10;
    return recorder;
}

// The checkpoint of `sim` with a platen test's section (io carries it, opaque).
Checkpoint checkpoint_of(const Simulation& sim) {
    Checkpoint c;
    c.case_fingerprint = 0x0123456789abcdefull;
    c.hfdem_version = "test";
    c.wall_seconds = 12.5;
    c.simulation = sim.state();
    const PlatenRecorder recorder = recorder_of();
    c.scenario = platen_section(recorder);
    return c;
}

const std::string file = "dir/checkpoint.bin";

std::string refusal(const std::string& bytes, std::uint64_t fingerprint = 0x0123456789abcdefull) {
    try {
        decode_checkpoint(bytes, fingerprint, file);
    } catch (const CheckpointError& e) {
        return e.what();
    }
    return "";
}

std::uint64_t bits(double v) {
    return std::bit_cast<std::uint64_t>(v);
}

// A fluid state in which every field differs from its default, with values a text
// format would lose; `particles` sizes the network positions (and bounds the ids).
FluidState unusual_fluid_state(const Particles& particles) {
    FluidState f;
    f.enabled = true;
    f.network_pairs = {{0, 1}, {1, 2}, {3, 4}, {6, 5}};
    f.network_position = particles.position;
    f.network_position[1].x = -0.0;
    f.network_position[2].y = std::numeric_limits<double>::quiet_NaN();
    f.borehole_ring = {6, 5, 4};
    f.width = 6.2e-3;
    f.height = 4.0e-3;
    DomainInventory& inv = f.inventory;
    inv.fluid_volume = {1e-9, -0.0, std::numeric_limits<double>::quiet_NaN()};
    inv.solid_volume = {2e-9, 0x1.23456789abcdfp-1000, 3e-9};
    inv.apparent_volume = {3e-9, 4e-9, std::numeric_limits<double>::infinity()};
    inv.floor_volume = {1e-12, std::numeric_limits<double>::denorm_min(), 2e-12};
    inv.pressure = {1.5e6, 0.0, -0.0};
    inv.kind = {DomainKind::rock, DomainKind::cavity, DomainKind::rock};
    inv.hit_floor = {1, 0, 1};
    inv.saturated_dry = {0, 1, 1};
    inv.bulk_modulus = 2.2e9;
    inv.counters.floor_hits = 3;
    inv.counters.floor_domains = 2;
    inv.counters.saturated_without_inflow = -1;
    inv.counters.capacity_change = -1.0 / 3.0 * 1e-12;
    inv.counters.floor_capacity = 2.5e-13;
    f.balance.injected = {1e-6, 1e-22};
    for (std::size_t side = 0; side < 4; ++side)
        f.balance.outflow[side] = {static_cast<double>(side + 1) * 1e-7,
                                   -static_cast<double>(side + 1) * 1e-23};
    f.balance.stored_at_start = 3e-9;
    f.injection_rate = 1e-5;
    f.time = 2.5e-4;
    f.topology_changes = 4;
    f.steps = 40;
    return f;
}

// The checkpoint with its checksum made right again after `bytes` were edited.
std::string resealed(std::string bytes) {
    const std::size_t checked = bytes.size() - checkpoint_checksum_size;
    const std::uint64_t sum = fnv1a64(std::string_view(bytes).substr(0, checked));
    for (std::size_t b = 0; b < 8; ++b)
        bytes[checked + b] = static_cast<char>((sum >> (8 * b)) & 0xff);
    return bytes;
}

void put_u64(std::string& bytes, std::size_t at, std::uint64_t v) {
    for (std::size_t b = 0; b < 8; ++b)
        bytes[at + b] = static_cast<char>((v >> (8 * b)) & 0xff);
}

} // namespace

TEST(Fnv1a64, MatchesThePublishedTestVectors) {
    EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
    EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
    EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
}

TEST(CheckpointFormat, HeaderLayoutIsAsDocumented) {
    Simulation sim = small_simulation();
    const std::string bytes = encode_checkpoint(checkpoint_of(sim));
    ASSERT_GT(bytes.size(), checkpoint_header_size + checkpoint_checksum_size);
    EXPECT_EQ(bytes.substr(0, 8), "HFDEMCKP");
    EXPECT_EQ(static_cast<unsigned char>(bytes[8]), checkpoint_format_version); // LE u32
    EXPECT_EQ(bytes[9], 0);
    EXPECT_EQ(static_cast<unsigned char>(bytes[16]), 0xefu); // fingerprint, LE
    EXPECT_EQ(static_cast<unsigned char>(bytes[23]), 0x01u);
    std::uint64_t payload = 0, checksum = 0;
    for (int b = 7; b >= 0; --b) {
        payload =
            (payload << 8) | static_cast<unsigned char>(bytes[24 + static_cast<std::size_t>(b)]);
        checksum = (checksum << 8) | static_cast<unsigned char>(
                                         bytes[bytes.size() - 8 + static_cast<std::size_t>(b)]);
    }
    EXPECT_EQ(payload, bytes.size() - checkpoint_header_size - checkpoint_checksum_size);
    EXPECT_EQ(checksum, fnv1a64(std::string_view(bytes).substr(0, bytes.size() - 8)));
}

TEST(CheckpointFormat, RoundTripIsExact) {
    Simulation sim = small_simulation();
    sim.run(40);
    Checkpoint original = checkpoint_of(sim);
    // Values a text format would lose.
    original.simulation.particles.rotation[1] = -0.0;
    original.simulation.particles.spin[2] = std::numeric_limits<double>::quiet_NaN();
    original.simulation.particles.moment[3] = 0x1.23456789abcdfp-1000;
    ASSERT_FALSE(original.simulation.bonds.empty());
    ASSERT_FALSE(original.simulation.contacts.empty());
    ASSERT_FALSE(original.simulation.wall_contacts.empty());
    Crack crack;
    crack.step = 17;
    crack.position = {1e-3, -2e-3};
    crack.mode = CrackMode::shear;
    crack.criterion = FailureCriterion::shear;
    crack.energy = 1.0 / 3.0;
    crack.particle_i = 1;
    crack.particle_j = 4;
    crack.bond = 2;
    original.simulation.cracks.push_back(crack);

    const std::string bytes = encode_checkpoint(original);
    const Checkpoint back = decode_checkpoint(bytes, original.case_fingerprint, file);
    // Every field is written (the codec's static_asserts tie it to the records), so
    // encoding the decoded checkpoint again gives the same bytes only if nothing changed.
    EXPECT_EQ(encode_checkpoint(back), bytes);

    const SimulationState& a = original.simulation;
    const SimulationState& b = back.simulation;
    EXPECT_EQ(back.hfdem_version, "test");
    ASSERT_EQ(b.particles.size(), a.particles.size());
    for (std::size_t k = 0; k < a.particles.size(); ++k) {
        EXPECT_EQ(bits(b.particles.position[k].x), bits(a.particles.position[k].x));
        EXPECT_EQ(bits(b.particles.velocity[k].y), bits(a.particles.velocity[k].y));
        EXPECT_EQ(bits(b.particles.force[k].x), bits(a.particles.force[k].x));
        EXPECT_EQ(bits(b.particles.rotation[k]), bits(a.particles.rotation[k]));
        EXPECT_EQ(bits(b.particles.spin[k]), bits(a.particles.spin[k]));
        EXPECT_EQ(bits(b.particles.moment[k]), bits(a.particles.moment[k]));
        EXPECT_EQ(bits(b.particles.mass[k]), bits(a.particles.mass[k]));
    }
    EXPECT_TRUE(std::signbit(b.particles.rotation[1]));
    EXPECT_TRUE(std::isnan(b.particles.spin[2]));
    ASSERT_EQ(b.bonds.size(), a.bonds.size());
    for (std::size_t k = 0; k < a.bonds.size(); ++k) {
        EXPECT_EQ(b.bonds[k].i, a.bonds[k].i);
        EXPECT_EQ(b.bonds[k].j, a.bonds[k].j);
        EXPECT_EQ(bits(b.bonds[k].shear_force), bits(a.bonds[k].shear_force));
        EXPECT_EQ(bits(b.bonds[k].moment), bits(a.bonds[k].moment));
        EXPECT_EQ(b.bonds[k].intact, a.bonds[k].intact);
    }
    ASSERT_EQ(b.contacts.size(), a.contacts.size());
    EXPECT_EQ(bits(b.contacts[0].shear_force), bits(a.contacts[0].shear_force));
    ASSERT_EQ(b.wall_contacts.size(), a.wall_contacts.size());
    EXPECT_EQ(b.wall_contacts[0].side, a.wall_contacts[0].side);
    ASSERT_EQ(b.cracks.size(), 1u);
    EXPECT_EQ(b.cracks[0].mode, CrackMode::shear);
    EXPECT_EQ(b.cracks[0].bond, 2);
    EXPECT_EQ(bits(b.cracks[0].energy), bits(1.0 / 3.0));
    EXPECT_EQ(b.walls[WallSide::top].control, WallControl::velocity);
    EXPECT_EQ(bits(b.walls[WallSide::top].position), bits(a.walls[WallSide::top].position));
    EXPECT_EQ(b.step, 40);
    EXPECT_EQ(bits(b.time), bits(a.time));
    EXPECT_EQ(bits(b.time_step), bits(a.time_step));
    EXPECT_EQ(b.neighbours_stale, a.neighbours_stale);
    EXPECT_EQ(b.neighbour_rebuilds, a.neighbour_rebuilds);
    EXPECT_EQ(b.position_at_rebuild.size(), a.position_at_rebuild.size());
    EXPECT_EQ(b.wall_position_at_rebuild, a.wall_position_at_rebuild);
    EXPECT_EQ(b.bond_forces.size(), a.bond_forces.size());

    // The scenario's section is carried byte for byte; the platen recorder reads it back.
    EXPECT_EQ(back.scenario.name, "platen");
    EXPECT_EQ(back.scenario.bytes, original.scenario.bytes);
    const PlatenRecorder r = read_platen_section(back.scenario, b.particles.size(), file);
    const PlatenRecorder expected = recorder_of();
    EXPECT_EQ(r.gauge_left, expected.gauge_left);
    EXPECT_EQ(r.gauge_right, expected.gauge_right);
    ASSERT_EQ(r.samples.size(), 2u);
    EXPECT_TRUE(std::signbit(r.samples[1].lateral_strain));
    EXPECT_EQ(r.samples[1].axial_stress, std::numeric_limits<double>::denorm_min());
    EXPECT_EQ(r.samples[1].kinetic_energy, std::numeric_limits<double>::infinity());
    EXPECT_EQ(r.samples[1].cracks_shear, -1);
    EXPECT_EQ(r.peak.step, 1);
    EXPECT_EQ(r.peak.value, 2.5e6);
    EXPECT_EQ(r.stop_reason, "stress fell");
    EXPECT_EQ(r.gauge_region, expected.gauge_region);
    ASSERT_EQ(r.gauge_reference.size(), 2u);
    EXPECT_TRUE(std::signbit(r.gauge_reference[1].y));
    EXPECT_EQ(r.samples[1].gauge_axial_strain, 5e-5);
    EXPECT_EQ(r.samples[1].gauge_lateral_strain, -std::numeric_limits<double>::denorm_min());
    EXPECT_EQ(r.peak_state.step, 10);
    EXPECT_EQ(r.peak_state.particles.size(), expected.peak_state.particles.size());
    EXPECT_EQ(bits(r.peak_state.particles.position[3].x),
              bits(expected.peak_state.particles.position[3].x));
    EXPECT_EQ(back.wall_seconds, 12.5);
}

// Every byte of the header and of the checksum, and every 5th of the payload (FNV-1a
// detects any single changed byte: each step of it is a bijection of its state).
bool sampled(std::size_t k, std::size_t size) {
    return k < checkpoint_header_size || k + checkpoint_checksum_size >= size || k % 5 == 0;
}

TEST(CheckpointFormat, FluidStateRoundTripIsExact) {
    Simulation sim = small_simulation();
    sim.run(40);
    Checkpoint original = checkpoint_of(sim);
    SimulationState& s = original.simulation;
    ASSERT_GE(s.bonds.size(), 2u);
    ASSERT_FALSE(s.contacts.empty());
    for (std::size_t k = 0; k < s.bonds.size(); ++k)
        s.bonds[k].adjoining = k % 2 == 0;
    s.contacts[0].adjoining = true;
    s.fluid = unusual_fluid_state(s.particles);

    const std::string bytes = encode_checkpoint(original);
    const Checkpoint back = decode_checkpoint(bytes, original.case_fingerprint, file);
    EXPECT_EQ(encode_checkpoint(back), bytes);

    for (std::size_t k = 0; k < s.bonds.size(); ++k)
        EXPECT_EQ(back.simulation.bonds[k].adjoining, k % 2 == 0) << k;
    EXPECT_TRUE(back.simulation.contacts[0].adjoining);
    const FluidState& a = s.fluid;
    const FluidState& b = back.simulation.fluid;
    EXPECT_TRUE(b.enabled);
    EXPECT_EQ(b.network_pairs, a.network_pairs);
    ASSERT_EQ(b.network_position.size(), a.network_position.size());
    for (std::size_t k = 0; k < a.network_position.size(); ++k) {
        EXPECT_EQ(bits(b.network_position[k].x), bits(a.network_position[k].x)) << k;
        EXPECT_EQ(bits(b.network_position[k].y), bits(a.network_position[k].y)) << k;
    }
    EXPECT_TRUE(std::signbit(b.network_position[1].x));
    EXPECT_TRUE(std::isnan(b.network_position[2].y));
    EXPECT_EQ(b.borehole_ring, a.borehole_ring);
    EXPECT_EQ(bits(b.width), bits(a.width));
    EXPECT_EQ(bits(b.height), bits(a.height));

    const DomainInventory& ia = a.inventory;
    const DomainInventory& ib = b.inventory;
    for (const auto field : {&DomainInventory::fluid_volume, &DomainInventory::solid_volume,
                             &DomainInventory::apparent_volume, &DomainInventory::floor_volume,
                             &DomainInventory::pressure}) {
        ASSERT_EQ((ib.*field).size(), 3u);
        for (std::size_t d = 0; d < 3; ++d)
            EXPECT_EQ(bits((ib.*field)[d]), bits((ia.*field)[d])) << d;
    }
    EXPECT_TRUE(std::signbit(ib.fluid_volume[1]));
    EXPECT_TRUE(std::isnan(ib.fluid_volume[2]));
    EXPECT_TRUE(std::signbit(ib.pressure[2]));
    EXPECT_EQ(ib.floor_volume[1], std::numeric_limits<double>::denorm_min());
    EXPECT_EQ(ib.kind, ia.kind);
    EXPECT_EQ(ib.hit_floor, ia.hit_floor);
    EXPECT_EQ(ib.saturated_dry, ia.saturated_dry);
    EXPECT_EQ(bits(ib.bulk_modulus), bits(2.2e9));
    EXPECT_EQ(ib.counters.floor_hits, 3);
    EXPECT_EQ(ib.counters.floor_domains, 2);
    EXPECT_EQ(ib.counters.saturated_without_inflow, -1);
    EXPECT_EQ(bits(ib.counters.capacity_change), bits(ia.counters.capacity_change));
    EXPECT_EQ(bits(ib.counters.floor_capacity), bits(ia.counters.floor_capacity));

    EXPECT_EQ(bits(b.balance.injected.sum), bits(1e-6));
    EXPECT_EQ(bits(b.balance.injected.compensation), bits(1e-22));
    for (std::size_t side = 0; side < 4; ++side) {
        EXPECT_EQ(bits(b.balance.outflow[side].sum), bits(a.balance.outflow[side].sum)) << side;
        EXPECT_EQ(bits(b.balance.outflow[side].compensation),
                  bits(a.balance.outflow[side].compensation))
            << side;
    }
    EXPECT_EQ(bits(b.balance.stored_at_start), bits(3e-9));
    EXPECT_EQ(bits(b.injection_rate), bits(1e-5));
    EXPECT_EQ(bits(b.time), bits(2.5e-4));
    EXPECT_EQ(b.topology_changes, 4);
    EXPECT_EQ(b.steps, 40);
}

TEST(CheckpointFormat, MalformedFluidStatesAreRefusedWithTheirReason) {
    Simulation sim = small_simulation();
    sim.run(40);
    const Checkpoint base = [&] {
        Checkpoint c = checkpoint_of(sim);
        c.simulation.fluid = unusual_fluid_state(c.simulation.particles);
        return c;
    }();
    ASSERT_EQ(refusal(encode_checkpoint(base)), "");
    const auto refused = [&](const auto& edit, const std::string& fragment) {
        Checkpoint c = base;
        edit(c.simulation.fluid);
        const std::string message = refusal(encode_checkpoint(c));
        EXPECT_NE(message.find("malformed payload: " + fragment), std::string::npos) << message;
    };
    refused([](FluidState& f) { f.inventory.kind[1] = static_cast<DomainKind>(5); },
            "fluid domain kind 5 is out of range");
    refused([](FluidState& f) { f.inventory.saturated_dry[2] = 2; }, "a flag holds 2");
    refused([](FluidState& f) { f.inventory.pressure.pop_back(); },
            "the fluid inventory's arrays differ in length (3 fluid volumes, but an array of 2)");
    refused([](FluidState& f) { f.inventory.hit_floor.push_back(0); },
            "the fluid inventory's arrays differ in length (3 fluid volumes, but an array of 4)");
    refused([](FluidState& f) { f.network_pairs[2].second = 99; },
            "fluid network pair 2 names particle 99 of 7");
    refused([](FluidState& f) { f.borehole_ring[0] = -1; },
            "borehole ring entry 0 names particle -1 of 7");
    refused([](FluidState& f) { f.network_position.pop_back(); },
            "the fluid network was built at 6 positions, but there are 7 particles");

    // A count too large for what is left is refused before anything is allocated. The
    // fluid follows the last rebuild position of the walls: find it by a marker.
    Checkpoint marked = base;
    ASSERT_FALSE(marked.simulation.wall_position_at_rebuild.empty());
    const double marker = 0x1.5eedf00dcafep-3;
    marked.simulation.wall_position_at_rebuild.back() = marker;
    const std::string bytes = encode_checkpoint(marked);
    std::string pattern(8, '\0');
    put_u64(pattern, 0, bits(marker));
    const std::size_t at = bytes.find(pattern);
    ASSERT_NE(at, std::string::npos);
    ASSERT_EQ(bytes.find(pattern, at + 1), std::string::npos);
    const FluidState& f = marked.simulation.fluid;
    const std::size_t pairs_at = at + 8 + 1; // after the marker and `enabled`
    const std::size_t volumes_at = pairs_at + 8 + 8 * f.network_pairs.size() + 8 +
                                   16 * f.network_position.size() + 8 + 4 * f.borehole_ring.size() +
                                   16;
    const std::uint64_t huge = std::uint64_t{1} << 62;
    for (const auto& [offset, what] :
         {std::pair<std::size_t, std::string>{pairs_at, "fluid network pair"},
          {volumes_at, "fluid domain"}}) {
        std::string damaged = bytes;
        put_u64(damaged, offset, huge);
        const std::string message = refusal(resealed(damaged));
        EXPECT_NE(message.find("malformed payload: " + what + " count " + std::to_string(huge) +
                               " cannot fit in the"),
                  std::string::npos)
            << message;
    }
}

TEST(CheckpointFormat, FlippedBytesAnywhereAreRefused) {
    Simulation sim = small_simulation();
    sim.run(5);
    const std::string bytes = encode_checkpoint(checkpoint_of(sim));
    for (std::size_t k = 0; k < bytes.size(); ++k) {
        if (!sampled(k, bytes.size()))
            continue;
        std::string damaged = bytes;
        damaged[k] = static_cast<char>(damaged[k] ^ 0x10);
        const std::string message = refusal(damaged);
        ASSERT_NE(message, "") << "byte " << k << " flipped, yet the checkpoint was accepted";
        EXPECT_NE(message.find(file), std::string::npos) << message;
        if (k >= checkpoint_header_size) {
            EXPECT_NE(message.find("checksum mismatch"), std::string::npos) << k << ": " << message;
        }
    }
}

TEST(CheckpointFormat, TruncationsAnywhereAreRefused) {
    Simulation sim = small_simulation();
    const std::string bytes = encode_checkpoint(checkpoint_of(sim));
    for (std::size_t size = 0; size < bytes.size(); ++size) {
        if (!sampled(size, bytes.size()))
            continue;
        const std::string message = refusal(bytes.substr(0, size));
        ASSERT_NE(message.find("truncated"), std::string::npos) << size << ": " << message;
        EXPECT_NE(message.find(file), std::string::npos);
    }
}

TEST(CheckpointFormat, NamesTheReasonOfEachRefusal) {
    Simulation sim = small_simulation();
    const std::string bytes = encode_checkpoint(checkpoint_of(sim));

    EXPECT_NE(refusal("PNG\x0d\x0a not a checkpoint at all, but long enough to hold a header")
                  .find("not an hfdem checkpoint"),
              std::string::npos);
    EXPECT_NE(refusal(bytes + "x").find("follow the checksum"), std::string::npos);
    EXPECT_NE(refusal(bytes, 42).find("written for another case"), std::string::npos);

    // Another format version: refused for the version, before the checksum is looked at.
    const std::string reads = "but this hfdem reads version " +
                              std::to_string(checkpoint_format_version) + ": it was written by ";
    std::string newer = bytes;
    newer[8] = static_cast<char>(checkpoint_format_version + 1);
    EXPECT_NE(refusal(newer).find("format version " +
                                  std::to_string(checkpoint_format_version + 1) + ", " + reads +
                                  "a newer hfdem"),
              std::string::npos)
        << refusal(newer);
    // Version 1 (before the fluid): its state lacks the fluid, so it cannot be resumed.
    std::string older = bytes;
    older[8] = 1;
    EXPECT_NE(refusal(older).find("format version 1, " + reads +
                                  "an older hfdem, whose state this one cannot resume"),
              std::string::npos)
        << refusal(older);

    // A payload that passes the checksum but breaks the format: a wall control of 7.
    Checkpoint odd = checkpoint_of(sim);
    odd.simulation.walls[WallSide::left].control = static_cast<WallControl>(7);
    EXPECT_NE(refusal(encode_checkpoint(odd)).find("malformed payload: wall control 7"),
              std::string::npos);
}

// The scenario's section: io only carries it; the recorder that reads it refuses one that
// is not its own, of another version, malformed or with bytes left over, naming the file.
TEST(CheckpointFormat, ScenarioSectionIsCheckedByItsReader) {
    const auto refusal_of = [](const ScenarioSection& section) -> std::string {
        try {
            (void)read_platen_section(section, 7, file);
        } catch (const CheckpointError& e) {
            return e.what();
        }
        return "";
    };
    PlatenRecorder bad = recorder_of();
    bad.peak.step = 5;
    EXPECT_NE(refusal_of(platen_section(bad)).find("peak sample 5"), std::string::npos);
    EXPECT_NE(refusal_of(platen_section(recorder_of())).find(""), std::string::npos);
    EXPECT_EQ(refusal_of(platen_section(recorder_of())), "");
    ScenarioSection other = platen_section(recorder_of());
    other.name = "hydrofrac";
    EXPECT_NE(refusal_of(other).find("checkpoint dir/checkpoint.bin refused: it holds the state "
                                     "of a hydrofrac run, not of a platen run"),
              std::string::npos)
        << refusal_of(other);
    ScenarioSection newer = platen_section(recorder_of());
    newer.version += 1;
    EXPECT_NE(refusal_of(newer).find("platen section is version 3"), std::string::npos);
    ScenarioSection longer = platen_section(recorder_of());
    longer.bytes += "x";
    EXPECT_NE(refusal_of(longer).find("1 bytes of the platen section are left over"),
              std::string::npos);
    ScenarioSection shorter = platen_section(recorder_of());
    shorter.bytes.pop_back();
    EXPECT_NE(refusal_of(shorter).find("malformed platen section"), std::string::npos);
    PlatenRecorder gauge = recorder_of();
    gauge.gauge_left = {0, 9};
    EXPECT_NE(refusal_of(platen_section(gauge)).find("lateral gauge names particle 9 of 7"),
              std::string::npos);
    PlatenRecorder region = recorder_of();
    region.gauge_reference.pop_back();
    EXPECT_NE(refusal_of(platen_section(region))
                  .find("the gauge region has 2 particles but 1 reference positions"),
              std::string::npos)
        << refusal_of(platen_section(region));
    PlatenRecorder peak = recorder_of();
    peak.peak_state.particles = Particles{};
    EXPECT_NE(refusal_of(platen_section(peak)).find("the peak's state holds 0 particles, not 7"),
              std::string::npos)
        << refusal_of(platen_section(peak));
}

TEST(CaseFingerprint, ChangesWithThePhysicsOnly) {
    CaseConfig base;
    const std::uint64_t reference = case_fingerprint(base);
    EXPECT_EQ(case_fingerprint(base), reference);

    CaseConfig seed = base;
    seed.packing.seed += 1;
    EXPECT_NE(case_fingerprint(seed), reference);
    CaseConfig modulus = base;
    modulus.rock.young_modulus = std::nextafter(modulus.rock.young_modulus, 1e300); // one ulp
    EXPECT_NE(case_fingerprint(modulus), reference);
    CaseConfig output = base;
    output.output.interval_steps += 1; // samples (and the stop test) fall elsewhere
    EXPECT_NE(case_fingerprint(output), reference);
    CaseConfig step = base;
    step.time.time_step = 1e-8;
    EXPECT_NE(case_fingerprint(step), reference);

    CaseConfig cosmetic = base;
    cosmetic.title = "another title";
    cosmetic.source_file = "elsewhere.toml";
    cosmetic.checkpoint.interval_steps = 1000;
    cosmetic.checkpoint.interval_wall_s = 1.0;
    EXPECT_EQ(case_fingerprint(cosmetic), reference);
}

TEST(SimulationState, RestoredSimulationContinuesBitIdentically) {
    Simulation original = small_simulation();
    original.run(60);
    const Checkpoint saved = checkpoint_of(original);
    const Checkpoint decoded =
        decode_checkpoint(encode_checkpoint(saved), saved.case_fingerprint, file);

    Simulation restored(Particles{}, Walls{}, original.parameters());
    restored.restore(decoded.simulation);
    EXPECT_EQ(encode_checkpoint(checkpoint_of(restored)), encode_checkpoint(saved));

    original.run(200);
    restored.run(200);
    EXPECT_EQ(restored.step_count(), 260);
    EXPECT_EQ(encode_checkpoint(checkpoint_of(restored)),
              encode_checkpoint(checkpoint_of(original)));
    // It moved: the comparison is not of two frozen states.
    EXPECT_NE(encode_checkpoint(checkpoint_of(original)), encode_checkpoint(saved));
}

TEST(SimulationState, InconsistentStatesAreRefusedAndLeaveTheSimulationAsItWas) {
    Simulation sim = small_simulation();
    sim.run(10);
    const std::string before = encode_checkpoint(checkpoint_of(sim));
    const SimulationState good = sim.state();

    const auto refused = [&](SimulationState s, const char* fragment) {
        try {
            sim.restore(s);
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
            EXPECT_EQ(encode_checkpoint(checkpoint_of(sim)), before);
            return;
        }
        ADD_FAILURE() << "accepted a state with " << fragment;
    };
    SimulationState s = good;
    s.bonds[0].j = 99;
    refused(s, "bond 0 names particle 99");
    s = good;
    s.particles.spin.pop_back();
    refused(s, "particle arrays differ");
    s = good;
    s.contacts.push_back(s.contacts.front());
    s.contact_forces.push_back({});
    refused(s, "not sorted");
    s = good;
    s.contacts.insert(s.contacts.begin(), Contact{{}, good.bonds[0].i, good.bonds[0].j});
    s.contact_forces.push_back({});
    refused(s, "bonded pair");
    s = good;
    s.bond_forces.pop_back();
    refused(s, "do not match");
    s = good;
    s.position_at_rebuild.clear();
    s.neighbours_stale = false;
    refused(s, "never built");
}
