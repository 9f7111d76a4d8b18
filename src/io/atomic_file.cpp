#include "io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <string>
#include <system_error>
#include <unistd.h>

namespace hfdem {

namespace {
std::runtime_error os_error(const std::string& what, const std::filesystem::path& path) {
    return std::runtime_error(what + " " + path.string() + ": " + std::strerror(errno));
}
} // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
    static std::atomic<std::uint64_t> writes{0};
    std::filesystem::path temporary = path;
    temporary += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(writes++);
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        throw os_error("cannot write", temporary);
    std::size_t written = 0;
    while (written < content.size()) {
        const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
        if (n < 0 && errno == EINTR)
            continue; // a signal (SIGINT/SIGTERM ask the run to stop) interrupted the call
        if (n < 0) {
            const auto error = os_error("write failed for", temporary);
            ::close(fd);
            throw error;
        }
        written += static_cast<std::size_t>(n);
    }
    // On disk before the rename: after a crash the name holds the old or the new file,
    // never a truncated one.
    if (::fsync(fd) != 0) {
        const auto error = os_error("cannot flush", temporary);
        ::close(fd);
        throw error;
    }
    if (::close(fd) != 0)
        throw os_error("cannot close", temporary);
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error)
        throw std::runtime_error("cannot rename " + temporary.string() + " to " + path.string() +
                                 ": " + error.message());
    // The rename itself is durable once the directory is flushed.
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
    const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir_fd >= 0) {
        ::fsync(dir_fd);
        ::close(dir_fd);
    }
}

} // namespace hfdem
