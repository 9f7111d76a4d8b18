// The output-directory rules (io/output_directory.hpp) and atomic writes.
#include "../support/scratch_directory.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/output_directory.hpp"
#include "io/plot_runner.hpp"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace hfdem;

namespace {
fs::path scratch(const std::string& name) {
    return hfdem::test::scratch_directory("outdir", name);
}

void touch(const fs::path& path) {
    std::ofstream(path) << "x";
}

std::string message_of(const fs::path& dir, OutputMode mode) {
    try {
        prepare_output_directory(dir, mode);
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST(OutputDirectory, FreshRunCreatesOrTakesAnEmptyDirectoryOnly) {
    const fs::path dir = scratch("fresh");
    EXPECT_EQ(message_of(dir / "new" / "deeper", OutputMode::fresh), "");
    EXPECT_TRUE(fs::is_directory(dir / "new" / "deeper"));
    EXPECT_EQ(message_of(dir / "new" / "deeper", OutputMode::fresh), ""); // empty: fine
    touch(dir / "new" / "deeper" / "summary.json");
    const std::string refused = message_of(dir / "new" / "deeper", OutputMode::fresh);
    EXPECT_NE(refused.find("is not empty"), std::string::npos) << refused;
    EXPECT_NE(refused.find("--overwrite"), std::string::npos) << refused;
    EXPECT_NE(refused.find("--resume"), std::string::npos) << refused;
    touch(dir / "file");
    EXPECT_NE(message_of(dir / "file", OutputMode::fresh).find("not a directory"),
              std::string::npos);
    fs::remove_all(dir);
}

TEST(OutputDirectory, OverwriteRemovesAnEarlierRunsCheckpointOnly) {
    const fs::path dir = scratch("overwrite");
    touch(dir / "summary.json");
    touch(dir / checkpoint_file_name);
    EXPECT_EQ(message_of(dir, OutputMode::overwrite), "");
    EXPECT_FALSE(fs::exists(dir / checkpoint_file_name));
    EXPECT_TRUE(fs::exists(dir / "summary.json"));
    fs::remove_all(dir);
}

TEST(OutputDirectory, OverwriteRemovesAnEarlierRunsFigures) {
    // They show the earlier run: a run with --no-plots must not leave them looking current.
    const fs::path dir = scratch("figures");
    fs::create_directories(dir / plot_directory_name);
    touch(dir / plot_directory_name / "fracture.png");
    touch(dir / "summary.json");
    EXPECT_EQ(message_of(dir, OutputMode::overwrite), "");
    EXPECT_FALSE(fs::exists(dir / plot_directory_name));
    EXPECT_TRUE(fs::exists(dir / "summary.json"));
    fs::remove_all(dir);
}

TEST(OutputDirectory, ResumeNeedsTheDirectoryAndItsCheckpoint) {
    const fs::path dir = scratch("resume");
    EXPECT_THROW(prepare_output_directory(dir / "absent", OutputMode::resume), CheckpointError);
    EXPECT_FALSE(fs::exists(dir / "absent"));
    const std::string none = message_of(dir, OutputMode::resume);
    EXPECT_NE(none.find("holds no checkpoint.bin"), std::string::npos) << none;
    touch(dir / "summary.json");
    touch(dir / checkpoint_file_name);
    EXPECT_EQ(message_of(dir, OutputMode::resume), "");
    EXPECT_TRUE(fs::exists(dir / checkpoint_file_name)); // kept: it is what resumes
    fs::remove_all(dir);
}

TEST(AtomicFile, ReplacesTheWholeFileAndLeavesNoTemporary) {
    const fs::path dir = scratch("atomic");
    write_file_atomically(dir / "a.txt", "first version, longer than the second\n");
    write_file_atomically(dir / "a.txt", "second\n");
    std::ifstream in(dir / "a.txt");
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(text.str(), "second\n");
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1)
        << "the temporary file is left";
    EXPECT_THROW(write_file_atomically(dir / "missing" / "a.txt", "x"), std::runtime_error);
    fs::remove_all(dir);
}

TEST(AtomicFile, WritersOfTheSameFileAtOnceEachLeaveAWholeFile) {
    // Two writers of one file at the same time (as the ranks of an MPI sweep write its
    // case files): no write fails, and the file is one of the two texts, whole.
    const fs::path dir = scratch("atomic-concurrent");
    const std::string a(100000, 'a'), b(50000, 'b');
    std::atomic<int> failures{0};
    const auto writer = [&](const std::string& text) {
        for (int k = 0; k < 200; ++k) {
            try {
                write_file_atomically(dir / "case.toml", text);
            } catch (const std::exception&) {
                ++failures;
            }
        }
    };
    std::thread first(writer, a), second(writer, b);
    first.join();
    second.join();
    EXPECT_EQ(failures.load(), 0);
    std::ifstream in(dir / "case.toml");
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_TRUE(text.str() == a || text.str() == b) << text.str().size() << " bytes";
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
    fs::remove_all(dir);
}
