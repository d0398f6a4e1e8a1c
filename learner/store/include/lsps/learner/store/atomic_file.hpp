// Crash-safe file writes: the new content goes to "<path>.tmp", is fsync'ed, renamed over <path>
// and the directory is fsync'ed, so a reader (or a resume after kill -9 / power loss) sees either
// the old file or the new one, never a mix. Throws std::runtime_error naming the file on failure.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace lsps::learner::store {

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

// The whole file as bytes; throws std::runtime_error naming the file if it cannot be read.
std::string read_whole_file(const std::filesystem::path& path);

// fsync of a directory (after creating or renaming files in it).
void sync_directory(const std::filesystem::path& dir);

}  // namespace lsps::learner::store
