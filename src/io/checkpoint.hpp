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
//       32     P  payload: hfdem version, SimulationState (fluid included), scenario
//                 recorder
//   32 + P     8  FNV-1a 64 of bytes [0, 32 + P)
//
// All numbers are little-endian; doubles are stored as their IEEE-754 bits, so a
// round trip is exact (NaN payloads and -0 included).

#include "io/case_config.hpp"
#include "scenarios/platen_recorder.hpp"
#include "simulation/simulation_state.hpp"

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hfdem {

inline constexpr std::string_view checkpoint_magic = "HFDEMCKP";
// 2: the fluid stage (FluidState) and the records' adjoining flags. A file of another
// version is refused; there is no conversion.
inline constexpr std::uint32_t checkpoint_format_version = 2;
inline constexpr std::size_t checkpoint_header_size = 32;
inline constexpr std::size_t checkpoint_checksum_size = 8;
// The name of the checkpoint in an output directory; only the latest is kept.
inline constexpr std::string_view checkpoint_file_name = "checkpoint.bin";

struct Checkpoint {
    std::uint64_t case_fingerprint = 0;
    std::string hfdem_version; // of the program that wrote it
    SimulationState simulation;
    PlatenRecorder recorder; // the platen tests' loop state (UCS, Brazilian)
};

// A checkpoint that cannot be used: the message names the file and the reason.
class CheckpointError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// FNV-1a 64-bit hash (offset basis 14695981039346656037, prime 1099511628211).
std::uint64_t fnv1a64(std::string_view bytes);

// A hash of every key of the case that shapes the results: all schema keys but the
// [checkpoint] table (intervals do not change the results) and the title. Values are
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
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
Checkpoint read_checkpoint(const std::filesystem::path& path, std::uint64_t expected_fingerprint);

} // namespace hfdem
