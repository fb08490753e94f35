// Internal: the SFL writer core shared by write_memory/write_file and StreamWriter.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "records.h"
#include "sfl/files.h"
#include "sfl/scene.h"

namespace sfl::detail {

/// Where written bytes go; supports patching 32-bit values written earlier.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void write(const std::uint8_t* p, std::size_t n) = 0;
  virtual void patch32(std::uint64_t off, std::uint32_t v) = 0;
  /// A buffer of n bytes to fill and then commit (avoids a copy where possible).
  virtual std::uint8_t* reserve(std::size_t n) = 0;
  virtual void commit(std::size_t n) = 0;
  std::uint64_t pos() const { return pos_; }

 protected:
  std::uint64_t pos_ = 0;
};

class MemorySink final : public Sink {
 public:
  void write(const std::uint8_t* p, std::size_t n) override;
  void patch32(std::uint64_t off, std::uint32_t v) override;
  std::uint8_t* reserve(std::size_t n) override;
  void commit(std::size_t n) override;
  std::vector<std::uint8_t> bytes;
};

/// Buffered writes into an AtomicFile; finish() commits it (without finish() the
/// temporary file is removed).
class FileSink final : public Sink {
 public:
  explicit FileSink(const std::filesystem::path& path);
  void write(const std::uint8_t* p, std::size_t n) override;
  void patch32(std::uint64_t off, std::uint32_t v) override;
  std::uint8_t* reserve(std::size_t n) override;
  void commit(std::size_t n) override;
  void finish();

 private:
  void flush();
  AtomicFile file_;
  std::vector<std::uint8_t> buf_;
  std::size_t used_ = 0;
  std::uint64_t flushed_ = 0;  // bytes already in the file
};

/// One directory entry to write.
struct OutEntry {
  std::uint16_t tag = 0, type = 0;
  std::uint32_t count = 0;
  std::vector<std::uint8_t> data;  ///< inline value bytes (<= 4) or out-of-line data
  bool out_of_line = false;
};

class WriterCore {
 public:
  WriterCore(Sink& sink, std::string name, const Header& header);
  /// `hint_resolutions`: number of resolutions the set will get, if known.
  void begin_set(const SurfelSet& set, std::optional<std::size_t> hint_resolutions);
  /// `proto`: resolution whose entry order / unknown entries / size are reproduced.
  void begin_resolution(const Resolution* proto);
  void write(const Resolution& chunk, std::size_t first, std::size_t n);
  void end_resolution();
  void end_set();
  void finish();

 private:
  using Out = OutEntry;
  struct Blob {
    std::vector<std::uint8_t> bytes;
    std::uint64_t base = 0;
    std::uint64_t entry_pos(std::size_t i) const { return base + 12 * i; }
  };
  Blob build(const std::vector<Out>& entries);
  std::vector<Out> order(const EntryOrder& order,
                         std::vector<std::pair<std::uint16_t, std::optional<Out>>> known);
  void write_blob(const Blob& b);
  void pad4();
  void ensure_list(bool has_sets);
  void ensure_set_dir(bool has_children);
  void check_offset();
  [[noreturn]] void fail(const std::string& what);

  Sink& sink_;
  std::string name_;
  std::uint64_t root_next_ = 0;
  const Header header_;
  bool list_written_ = false, finished_ = false;
  std::optional<std::uint64_t> list_num_sets_;
  std::uint64_t list_children_ = 0, list_next_ = 0;
  std::uint32_t num_sets_ = 0;
  bool in_set_ = false, set_dir_written_ = false;
  SurfelSet set_;
  std::optional<std::size_t> set_hint_;
  std::optional<RecordPlan> plan_;
  RecordLayout layout_;
  std::optional<std::uint64_t> set_num_res_;
  std::uint64_t set_children_ = 0, set_next_ = 0;
  std::uint32_t num_res_ = 0;
  bool in_res_ = false;
  std::optional<std::uint64_t> res_num_;
  std::uint64_t res_data_ = 0, res_link_ = 0, data_start_ = 0, num_surfels_ = 0;
  std::vector<std::uint8_t> scratch_;
};

}  // namespace sfl::detail
