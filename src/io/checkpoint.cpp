#include "io/checkpoint.hpp"

#include "io/atomic_file.hpp"
#include "io/case_schema.hpp"
#include "io/state_codec.hpp"

#include <bit>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace hfdem {

std::uint64_t fnv1a64(std::string_view bytes) {
    std::uint64_t hash = 14695981039346656037ull;
    for (const char c : bytes) {
        hash ^= static_cast<unsigned char>(c);
        hash *= 1099511628211ull;
    }
    return hash;
}

std::uint64_t case_fingerprint(const CaseConfig& config) {
    std::string text;
    auto it = std::back_inserter(text);
    for (const SchemaKey& key : case_schema().keys) {
        if (key.table() == "checkpoint" || key.path == "title" || !key.fingerprinted)
            continue;
        const auto value = key.fetch(config);
        if (!value)
            fmt::format_to(it, "{}=unset\n", key.path);
        else if (const auto* real = std::get_if<double>(&*value))
            fmt::format_to(it, "{}=f{:016x}\n", key.path, std::bit_cast<std::uint64_t>(*real));
        else if (const auto* integer = std::get_if<std::int64_t>(&*value))
            fmt::format_to(it, "{}=i{}\n", key.path, *integer);
        else
            fmt::format_to(it, "{}=s{}\n", key.path, std::get<std::string>(*value));
    }
    return fnv1a64(text);
}

namespace {

std::uint64_t read_u64(std::string_view bytes, std::size_t at) {
    BinaryReader r(bytes.substr(at, 8));
    return r.u64();
}

std::uint32_t read_u32(std::string_view bytes, std::size_t at) {
    BinaryReader r(bytes.substr(at, 4));
    return r.u32();
}

} // namespace

std::string encode_checkpoint(const Checkpoint& checkpoint) {
    std::string payload;
    BinaryWriter p(payload);
    p.text(checkpoint.hfdem_version);
    p.f64(checkpoint.wall_seconds);
    put_simulation_state(p, checkpoint.simulation);
    p.text(checkpoint.scenario.name);
    p.u32(checkpoint.scenario.version);
    p.text(checkpoint.scenario.bytes);

    std::string out;
    out.reserve(checkpoint_header_size + payload.size() + checkpoint_checksum_size);
    out.append(checkpoint_magic);
    BinaryWriter w(out);
    w.u32(checkpoint_format_version);
    w.u32(0);
    w.u64(checkpoint.case_fingerprint);
    w.count(payload.size());
    out.append(payload);
    w.u64(fnv1a64(out));
    return out;
}

Checkpoint decode_checkpoint(std::string_view bytes, std::uint64_t expected_fingerprint,
                             const std::string& file_name) {
    const auto refuse = [&](const std::string& reason) {
        return CheckpointError(fmt::format("checkpoint {} refused: {}", file_name, reason));
    };
    const std::size_t minimum = checkpoint_header_size + checkpoint_checksum_size;
    if (bytes.size() >= checkpoint_magic.size() &&
        bytes.substr(0, checkpoint_magic.size()) != checkpoint_magic)
        throw refuse("not an hfdem checkpoint (the file does not start with \"HFDEMCKP\")");
    if (bytes.size() < minimum)
        throw refuse(fmt::format("the file is truncated: {} bytes, shorter than the {}-byte "
                                 "header and checksum",
                                 bytes.size(), minimum));
    const std::uint32_t version = read_u32(bytes, 8);
    if (version != checkpoint_format_version)
        throw refuse(fmt::format(
            "format version {}, but this hfdem reads version {}: {}", version,
            checkpoint_format_version,
            version < checkpoint_format_version
                ? "it was written by an older hfdem, whose state this one cannot resume (start "
                  "the run again with --overwrite, or finish it with the hfdem that began it)"
                : "it was written by a newer hfdem"));
    const std::uint64_t payload_size = read_u64(bytes, 24);
    const std::uint64_t available = bytes.size() - minimum;
    if (payload_size > available)
        throw refuse(fmt::format("the file is truncated: {} bytes, the header announces {}",
                                 bytes.size(), payload_size + minimum));
    if (payload_size < available)
        throw refuse(fmt::format("{} bytes follow the checksum (the header announces {} bytes "
                                 "in all)",
                                 available - payload_size, payload_size + minimum));
    const std::size_t checked = checkpoint_header_size + static_cast<std::size_t>(payload_size);
    const std::uint64_t stored = read_u64(bytes, checked);
    const std::uint64_t computed = fnv1a64(bytes.substr(0, checked));
    if (stored != computed)
        throw refuse(fmt::format("checksum mismatch (stored {:016x}, computed {:016x}): the file "
                                 "is corrupt",
                                 stored, computed));
    const std::uint64_t fingerprint = read_u64(bytes, 16);
    if (fingerprint != expected_fingerprint)
        throw refuse(fmt::format(
            "it was written for another case (case fingerprint {:016x}, this case has "
            "{:016x}): a key that shapes the results differs (seed, material, geometry, "
            "loading, time step, output interval...)",
            fingerprint, expected_fingerprint));

    Checkpoint checkpoint;
    checkpoint.case_fingerprint = fingerprint;
    try {
        BinaryReader r(
            bytes.substr(checkpoint_header_size, static_cast<std::size_t>(payload_size)));
        checkpoint.hfdem_version = r.text("version length");
        checkpoint.wall_seconds = r.f64();
        checkpoint.simulation = get_simulation_state(r);
        checkpoint.scenario.name = r.text("scenario section name length");
        checkpoint.scenario.version = r.u32();
        checkpoint.scenario.bytes = r.text("scenario section length");
        if (r.remaining() != 0)
            throw MalformedData{
                fmt::format("{} bytes of the payload are left over", r.remaining())};
    } catch (const MalformedData& m) {
        throw refuse("malformed payload: " + m.what);
    }
    return checkpoint;
}

std::size_t write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint) {
    const std::string bytes = encode_checkpoint(checkpoint);
    write_file_atomically(path, bytes);
    return bytes.size();
}

Checkpoint read_checkpoint(const std::filesystem::path& path, std::uint64_t expected_fingerprint) {
    std::error_code error;
    if (!std::filesystem::exists(path, error))
        throw CheckpointError(
            fmt::format("no checkpoint to resume from: {} does not exist", path.string()));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw CheckpointError(
            fmt::format("checkpoint {} refused: cannot open it for reading", path.string()));
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad())
        throw CheckpointError(fmt::format("checkpoint {} refused: read error", path.string()));
    return decode_checkpoint(bytes, expected_fingerprint, path.string());
}

} // namespace hfdem
