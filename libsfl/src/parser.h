// Internal: the SFL parser shared by read_memory/read_file, StreamReader and dump_bytes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "records.h"
#include "sfl/error.h"
#include "sfl/files.h"
#include "sfl/scene.h"

namespace sfl::detail {

/// Random-access bytes: a memory buffer or a file read with pread.
class Source {
 public:
  virtual ~Source() = default;
  virtual std::uint64_t size() const = 0;
  /// Reads [off, off+n); the caller has checked the bounds.
  virtual void read(std::uint64_t off, std::size_t n, std::uint8_t* dst) const = 0;
  /// The whole content if it is in memory, else nullptr.
  virtual const std::uint8_t* data() const { return nullptr; }
};

class MemorySource final : public Source {
 public:
  MemorySource(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  std::uint64_t size() const override { return n_; }
  void read(std::uint64_t off, std::size_t n, std::uint8_t* dst) const override;
  const std::uint8_t* data() const override { return p_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
};

/// A regular file read with pread (opened through the input gate of sfl/files.h).
class FileSource final : public Source {
 public:
  explicit FileSource(const std::filesystem::path& path) : file_(path) {}
  std::uint64_t size() const override { return file_.size(); }
  void read(std::uint64_t off, std::size_t n, std::uint8_t* dst) const override {
    file_.read_at(off, dst, n);
  }
  const InputFile& file() const { return file_; }

 private:
  InputFile file_;
};

/// Where a resolution's records are.
struct ResolutionInfo {
  std::uint64_t num_surfels = 0;
  std::uint64_t data_offset = 0;
  std::uint64_t available = 0;  ///< records present (== num_surfels unless tolerant)
};

/// Per-set decoding state.
struct SetInfo {
  std::optional<RecordPlan> plan;
  std::vector<ResolutionInfo> resolutions;
};

/// What the tolerant (dump) mode noticed.
struct ParseNotes {
  bool open_failed = false;
  struct Res {
    bool failed = false;
    bool records_failed = false;
    std::uint64_t fail_at = 0;
    std::uint64_t num_surfels = 0;  ///< NUM_SURFELS as stored
  };
  struct Set {
    bool failed = false;
    std::vector<Res> resolutions;
    /// Resolutions after the last one in `resolutions`, all unreachable (failed).
    std::uint32_t unreachable_resolutions = 0;
  };
  std::vector<Set> sets;
  /// Sets after the last one in `sets`, all unreachable (failed).
  std::uint32_t unreachable_sets = 0;
};

/// Parses the whole tree. Strict mode throws sfl::Error at the first problem;
/// tolerant mode (notes != nullptr) records failures like the original library's
/// reader and carries on. With load_records, resolutions get their surfels.
/// `warn` (may be empty) hears of the malformations both modes tolerate.
void parse(const Source& src, const std::string& name, Scene& scene, std::vector<SetInfo>& info,
           bool load_records, ParseNotes* notes, const WarningHandler& warn = {});

/// Decodes records [first, first+n) of a resolution into `out` (prepared by the caller).
void load_records(const Source& src, const std::string& name, const RecordPlan& plan,
                  const ResolutionInfo& res, std::uint64_t first, std::uint64_t n,
                  Resolution& out, std::uint64_t out_first);

}  // namespace sfl::detail
