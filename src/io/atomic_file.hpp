#pragma once

#include <filesystem>
#include <string_view>

namespace hfdem {

// Writes `content` to `path` through a temporary file in the same directory and a
// rename, so a reader (or a killed run) never sees a half-written file.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

} // namespace hfdem
