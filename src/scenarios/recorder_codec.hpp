#pragma once

// The codecs of the plain-data parts the scenarios' recorders share (the confinement's
// state, the snapshot list, optional indices), for their checkpoint sections.

#include "analysis/peak_tracker.hpp"
#include "io/binary_codec.hpp"
#include "io/snapshot_files.hpp"
#include "scenarios/confinement.hpp"

#include <cstddef>
#include <optional>

namespace hfdem {

void put(BinaryWriter& w, const ConfinementState& c);
ConfinementState get_confinement(BinaryReader& r);
void put_optional_index(BinaryWriter& w, const std::optional<std::size_t>& index);
std::optional<std::size_t> get_optional_index(BinaryReader& r);
void put(BinaryWriter& w, const PeakTracker& p);
PeakTracker get_peak(BinaryReader& r);
void put(BinaryWriter& w, const SnapshotEntry& e);
SnapshotEntry get_snapshot_entry(BinaryReader& r);
void put_particle_ids(BinaryWriter& w, const std::vector<std::int32_t>& ids);
// Particle ids, each checked to name one of `particles` particles (`what` in the message).
std::vector<std::int32_t> get_particle_ids(BinaryReader& r, std::size_t particles,
                                           const char* what);

} // namespace hfdem
