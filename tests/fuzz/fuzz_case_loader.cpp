// libFuzzer target of the case-file loader: any text must either load or be refused
// with an InputError that says something. Any other exception, a crash, a sanitizer
// report, a leak or a hang (-timeout) is a finding. See docs/long-runs.md, "Fuzzing".
#include "core/error.hpp"
#include "io/case_config.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {
[[noreturn]] void finding(const char* what) {
    std::fprintf(stderr, "fuzz_case_loader: %s\n", what);
    std::abort();
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const hfdem::CaseConfig config = hfdem::parse_case_text(text, "fuzz.toml");
        if (config.source_file != "fuzz.toml")
            finding("a loaded case lost its file name");
    } catch (const hfdem::InputError& error) {
        // A refusal must name at least one issue, each with a message, all in what().
        if (error.issues().empty())
            finding("an InputError without issues");
        for (const auto& issue : error.issues())
            if (issue.message.empty() || issue.file != "fuzz.toml")
                finding("an issue without a message or with another file name");
        if (std::string(error.what()).empty())
            finding("an InputError with an empty message");
    }
    return 0;
}
