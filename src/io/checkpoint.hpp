#pragma once

// Checkpoints: everything a run needs to continue bit-identically, in a versioned
// binary file with a checksum (docs/long-runs.md describes the layout).
//
//   offset  size  field
//        0     8  magic "HFDEMCKP"
//        8     4  format version (little-endian u32), checkpoint_format_version
//       12     4  reserved, 0
//       16     8  fingerprint of the case's physics (case_fingerprint)
//       24     8  payload size P in bytes
//       32     P  payload: hfdem version, wall seconds so far, SimulationState (fluid
//                 included), the scenario's section (name, version, bytes: opaque to io)
//   32 + P     8  FNV-1a 64 of bytes [0, 32 + P)
//
// All numbers are little-endian; doubles are stored as their IEEE-754 bits, so a
// round trip is exact (NaN payloads and -0 included).

#include "io/binary_codec.hpp"
#include "io/case_config.hpp"
#include "simulation/simulation_state.hpp"

#include <cstdint>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hfdem {

inline constexpr std::string_view checkpoint_magic = "HFDEMCKP";
// 2: the fluid stage (FluidState) and the records' adjoining flags. 3: the scenario's
// state as an opaque, versioned section. 4: one spring-state record. 5: the phase of the
// multi-rate flow (FluidState: steps and time since the last flow step, its side flow
// rates). A file of another version is refused; there is no conversion.
inline constexpr std::uint32_t checkpoint_format_version = 5;
inline constexpr std::size_t checkpoint_header_size = 32;
inline constexpr std::size_t checkpoint_checksum_size = 8;
// The name of the checkpoint in an output directory; only the latest is kept.
inline constexpr std::string_view checkpoint_file_name = "checkpoint.bin";

// The scenario's part of a checkpoint: its loop state (samples so far, detectors, the
// phase it is in), written and read by the scenario's recorder with io/binary_codec.hpp.
// io only carries it: it knows no scenario type (serialization depends on what it saves,
// never the reverse).
struct ScenarioSection {
    std::string name;          // which recorder wrote it: "platen", "hydrofrac", ...
    std::uint32_t version = 0; // the recorder's own format version
    std::string bytes;
};

struct Checkpoint {
    std::uint64_t case_fingerprint = 0;
    std::string hfdem_version; // of the program that wrote it
    double wall_seconds = 0.0; // of the run's sessions up to this checkpoint
    SimulationState simulation;
    ScenarioSection scenario;
};

// A checkpoint that cannot be used: the message names the file and the reason.
class CheckpointError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// The scenario's section decoded by `read` (a function of BinaryReader&), after checking
// that the section is the scenario's (`name`) in the recorder's `version`; a section
// that is not, that `read` finds malformed or that has bytes left over is refused with
// a CheckpointError naming `file_name`.
template <class Read>
auto decode_scenario_section(const ScenarioSection& section, std::string_view name,
                             std::uint32_t version, const std::string& file_name, Read read) {
    const auto refuse = [&](const std::string& reason) {
        return CheckpointError(fmt::format("checkpoint {} refused: {}", file_name, reason));
    };
    if (section.name != name)
        throw refuse(fmt::format("it holds the state of a {} run, not of a {} run",
                                 section.name.empty() ? "different" : section.name, name));
    if (section.version != version)
        throw refuse(fmt::format("its {} section is version {}, this hfdem reads version {}", name,
                                 section.version, version));
    try {
        BinaryReader r(section.bytes);
        auto value = read(r);
        if (r.remaining() != 0)
            throw MalformedData{
                fmt::format("{} bytes of the {} section are left over", r.remaining(), name)};
        return value;
    } catch (const MalformedData& m) {
        throw refuse(fmt::format("malformed {} section: {}", name, m.what));
    }
}

// FNV-1a 64-bit hash (offset basis 14695981039346656037, prime 1099511628211).
std::uint64_t fnv1a64(std::string_view bytes);

// A hash of every key of the case that shapes the results: all schema keys but the
// [checkpoint] table (intervals do not change the results), the title and the keys that
// only end a run or shape its report (SchemaKey::fingerprinted false). Values are
// hashed exactly (the bits of doubles), so a different seed, modulus or output
// interval gives a different fingerprint.
std::uint64_t case_fingerprint(const CaseConfig& config);

std::string encode_checkpoint(const Checkpoint& checkpoint);
// Decodes and checks, in this order: length, magic, format version, checksum, case
// fingerprint, payload. Throws CheckpointError "checkpoint FILE refused: REASON".
Checkpoint decode_checkpoint(std::string_view bytes, std::uint64_t expected_fingerprint,
                             const std::string& file_name);

// Written atomically (temporary file, then rename): the previous checkpoint stays
// whole until the new one has replaced it.
// Returns the file's size in bytes.
std::size_t write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
Checkpoint read_checkpoint(const std::filesystem::path& path, std::uint64_t expected_fingerprint);

} // namespace hfdem
