#pragma once

#include <filesystem>
#include <string_view>

namespace hfdem {

// Writes `content` to `path` through a temporary file in the same directory
// (`path` + ".tmp." + process id + "." + a count of the process's writes), flushed to
// disk, then renamed over `path`: a reader, a killed run or a crash never sees a
// half-written file, only the old one or the new one. The temporary name is the
// writer's own, so writers of the same file at the same time (the ranks of an MPI sweep
// writing its case files, the tasks of a Slurm array rebuilding the table) each put a
// whole file there; the last rename wins.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

} // namespace hfdem
