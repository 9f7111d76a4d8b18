#include "core/error.hpp"

#include <sstream>

namespace hfdem {

InputError::InputError(std::vector<InputIssue> issues)
    : std::runtime_error(format_issues(issues)), issues_(std::move(issues)) {}

std::string format_issues(const std::vector<InputIssue>& issues) {
    std::ostringstream out;
    for (const auto& issue : issues) {
        out << issue.file;
        if (issue.line > 0)
            out << ':' << issue.line;
        out << ": " << (issue.key.empty() ? "" : "key '" + issue.key + "': ") << issue.message
            << '\n';
    }
    return out.str();
}

} // namespace hfdem
