#include "levelset/surfels/file_gate.h"

#include "levelset/base/error.h"

#include <sfl/error.h>
#include <sfl/files.h>

#include <new>
#include <vector>

namespace levelset::surfels {
namespace {

namespace fs = std::filesystem;

/// Whether the folder `path` would be written in exists.
bool folder_exists(const fs::path& path) {
  std::error_code ec;
  const fs::path folder = fs::absolute(path, ec).parent_path();
  return !ec && fs::is_directory(folder, ec);
}

} // namespace

void check_input_file(const fs::path& path) {
  try {
    sfl::check_input_file(path);
  } catch (const sfl::Error& e) {
    throw from_sfl_error(e, ErrorKind::BadInput);
  }
}

std::string read_input_file(const fs::path& path, std::uint64_t max_bytes) {
  try {
    const sfl::InputFile file(path);
    if (file.size() > max_bytes)
      throw bad_input("the file has " + std::to_string(file.size()) + " bytes, more than the " +
                          std::to_string(max_bytes) + " this reader accepts",
                      {.file = path.string()});
    return file.read_text();
  } catch (const sfl::Error& e) {
    throw from_sfl_error(e, ErrorKind::BadInput);
  } catch (const std::bad_alloc&) {
    throw bad_input("out of memory while reading the file", {.file = path.string()});
  }
}

void check_outputs(std::span<const fs::path> inputs, std::span<const fs::path> outputs) {
  // libsfl's gate refuses outputs in missing folders; such an output cannot be an existing
  // file, so it only has to differ from the other new outputs, compared after resolving.
  std::vector<fs::path> in_existing_folders;
  std::vector<std::pair<fs::path, fs::path>> in_new_folders; // resolved, as given
  for (const fs::path& out : outputs) {
    if (out == "-" || out.empty() || folder_exists(out)) {
      in_existing_folders.push_back(out);
      continue;
    }
    std::error_code ec;
    fs::path resolved = fs::weakly_canonical(fs::absolute(out), ec);
    if (ec) resolved = fs::absolute(out).lexically_normal();
    for (const auto& [other, given] : in_new_folders)
      if (other == resolved)
        throw usage_error(out.string() + ": is also the output " + given.string() + " of this run (the same file)");
    in_new_folders.emplace_back(std::move(resolved), out);
  }
  try {
    sfl::check_outputs(inputs, in_existing_folders);
  } catch (const sfl::Error& e) {
    throw from_sfl_error(e, ErrorKind::Usage);
  }
}

} // namespace levelset::surfels
