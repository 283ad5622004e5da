#pragma once
// Outputs are written to a temporary file beside the destination and renamed into place on
// success, so a failed run leaves nothing half-written. Every file pelt reads is noted, and an
// output whose path is one of them is refused: nothing the user gave is overwritten.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace pelt {

// Records that `path` was read as input (so it will never be an output).
void note_input(const std::filesystem::path& path);
// Throws InputError(path, ...) when `path` names a file that was read as input.
void refuse_if_input(const std::filesystem::path& path);
// Every path noted so far (canonical), in order of their names.
std::vector<std::filesystem::path> noted_inputs();

// A temporary file that becomes `final_path` on commit(); removed if never committed.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path final_path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& final_path() const { return final_; }
  // Renames the temporary file onto the final path; throws InputError when that fails.
  void commit();

 private:
  std::filesystem::path final_, temp_;
  bool committed_ = false;
};

// Writes `bytes` to `path` atomically.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// Reads a whole file; throws InputError naming it when it is missing, a folder or unreadable.
// Refuses files larger than the memory ceiling before reading.
std::string read_file(const std::filesystem::path& path);

// Throws InputError when `path` is not an existing regular file (missing, a folder, ...).
void require_regular_file(const std::filesystem::path& path);

}  // namespace pelt
