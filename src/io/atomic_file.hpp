#pragma once

#include <filesystem>
#include <string_view>

namespace hfdem {

// Writes `content` to `path` through a temporary file in the same directory
// (`path` + ".tmp"), flushed to disk, then renamed over `path`: a reader, a killed
// run or a crash never sees a half-written file, only the old one or the new one.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

} // namespace hfdem
