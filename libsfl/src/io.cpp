#include "sfl/io.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstring>

#include "detail.h"
#include "parser.h"
#include "sfl/error.h"
#include "writer.h"

namespace sfl {

namespace {

void write_scene(detail::WriterCore& w, const Scene& scene) {
  for (const SurfelSet& set : scene.sets) {
    w.begin_set(set, set.resolutions().size());
    for (const Resolution& r : set.resolutions()) {
      w.begin_resolution(&r);
      w.write(r, 0, r.size());
      w.end_resolution();
    }
    w.end_set();
  }
  w.finish();
}

/// Runs `read`, turning std::bad_alloc (a file too large for the memory left) into an
/// Error naming the file; counts are checked before allocating, so this takes a file
/// that really holds that much data.
template <class Read>
auto guard_memory(const std::string& name, std::uint64_t size, Read&& read) {
  try {
    return read();
  } catch (const std::bad_alloc&) {
    throw detail::out_of_memory(name, size);
  }
}

}  // namespace

Scene read_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                  const ReadOptions& options) {
  return guard_memory(name, bytes.size(), [&] {
    detail::MemorySource src(bytes.data(), bytes.size());
    Scene scene;
    std::vector<detail::SetInfo> info;
    detail::parse(src, name, scene, info, true, nullptr, options.on_warning);
    return scene;
  });
}

Scene read_file(const std::filesystem::path& path, const ReadOptions& options) {
  detail::FileSource file(path);
  const std::string name = path.string();
  return guard_memory(name, file.size(), [&] {
    if (file.size() > 0) {
      // Map the file (pages straight from the page cache, no copy); fall back to pread.
      void* p = ::mmap(nullptr, static_cast<std::size_t>(file.size()), PROT_READ,
                       MAP_PRIVATE | MAP_POPULATE, file.file().fd(), 0);
      if (p != MAP_FAILED) {
        struct Unmap {
          void* p;
          std::size_t n;
          ~Unmap() { ::munmap(p, n); }
        } guard{p, static_cast<std::size_t>(file.size())};
        detail::MemorySource src(static_cast<const std::uint8_t*>(p), guard.n);
        Scene scene;
        std::vector<detail::SetInfo> info;
        detail::parse(src, name, scene, info, true, nullptr, options.on_warning);
        return scene;
      }
    }
    Scene scene;
    std::vector<detail::SetInfo> info;
    detail::parse(file, name, scene, info, true, nullptr, options.on_warning);
    return scene;
  });
}

std::vector<std::uint8_t> write_memory(const Scene& scene) {
  detail::MemorySink sink;
  std::size_t estimate = 4096;  // directories and metadata, grown as needed
  for (const SurfelSet& set : scene.sets) {
    std::size_t rs = set.write_layout().surfel_size;
    for (const Resolution& r : set.resolutions()) estimate += r.size() * rs + 256;
  }
  sink.bytes.reserve(estimate);
  detail::WriterCore w(sink, "<memory>", scene.header);
  write_scene(w, scene);
  return std::move(sink.bytes);
}

void write_file(const std::filesystem::path& path, const Scene& scene) {
  detail::FileSink sink(path);
  detail::WriterCore w(sink, path.string(), scene.header);
  write_scene(w, scene);
  sink.finish();
}

// ---- StreamReader ------------------------------------------------------------

struct StreamReader::Impl {
  std::unique_ptr<detail::Source> source;
  std::string name;
  Scene structure;
  std::vector<detail::SetInfo> info;
};

StreamReader::StreamReader(const std::filesystem::path& path, const ReadOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->source = std::make_unique<detail::FileSource>(path);
  impl_->name = path.string();
  detail::parse(*impl_->source, impl_->name, impl_->structure, impl_->info, false, nullptr,
                options.on_warning);
}

StreamReader::StreamReader(std::span<const std::uint8_t> bytes, std::string name,
                           const ReadOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->source = std::make_unique<detail::MemorySource>(bytes.data(), bytes.size());
  impl_->name = std::move(name);
  detail::parse(*impl_->source, impl_->name, impl_->structure, impl_->info, false, nullptr,
                options.on_warning);
}

StreamReader::~StreamReader() = default;
StreamReader::StreamReader(StreamReader&&) noexcept = default;
StreamReader& StreamReader::operator=(StreamReader&&) noexcept = default;

const Scene& StreamReader::structure() const { return impl_->structure; }

std::size_t StreamReader::num_surfels(std::size_t set, std::size_t res) const {
  if (set >= impl_->info.size() || res >= impl_->info[set].resolutions.size())
    throw Error(impl_->name, Error::kNoOffset, "no such surfel set / resolution");
  return static_cast<std::size_t>(impl_->info[set].resolutions[res].num_surfels);
}

std::size_t StreamReader::read(std::size_t set, std::size_t res, std::size_t first,
                               std::size_t count, Resolution& out) {
  num_surfels(set, res);  // checks the indices
  return read_with(set, res, first, count, out, *impl_->info[set].plan);
}

std::size_t StreamReader::read(std::size_t set, std::size_t res, std::size_t first,
                               std::size_t count, Resolution& out,
                               std::span<const Property> properties) {
  num_surfels(set, res);  // checks the indices
  return read_with(set, res, first, count, out, impl_->info[set].plan->subset(properties));
}

std::size_t StreamReader::read_with(std::size_t set, std::size_t res, std::size_t first,
                                    std::size_t count, Resolution& out,
                                    const detail::RecordPlan& plan) {
  std::size_t total = num_surfels(set, res);
  std::size_t n = first >= total ? 0 : std::min(count, total - first);
  return guard_memory(impl_->name, impl_->source->size(), [&] {
    plan.prepare(out, n);
    detail::load_records(*impl_->source, impl_->name, plan, impl_->info[set].resolutions[res],
                         first, n, out, 0);
    return n;
  });
}

// ---- StreamWriter ------------------------------------------------------------

struct StreamWriter::Impl {
  explicit Impl(const std::filesystem::path& p, const Header& h)
      : sink(p), core(sink, p.string(), h) {}
  detail::FileSink sink;
  detail::WriterCore core;
};

StreamWriter::StreamWriter(const std::filesystem::path& path, const Header& header)
    : impl_(std::make_unique<Impl>(path, header)) {}
StreamWriter::~StreamWriter() = default;
StreamWriter::StreamWriter(StreamWriter&&) noexcept = default;
StreamWriter& StreamWriter::operator=(StreamWriter&&) noexcept = default;

void StreamWriter::begin_set(const SurfelSet& set) {
  impl_->core.begin_set(set, set.resolutions().empty()
                                 ? std::nullopt
                                 : std::optional<std::size_t>(set.resolutions().size()));
}
void StreamWriter::begin_resolution() { impl_->core.begin_resolution(nullptr); }
void StreamWriter::write(const Resolution& chunk) { impl_->core.write(chunk, 0, chunk.size()); }
void StreamWriter::end_resolution() { impl_->core.end_resolution(); }
void StreamWriter::end_set() { impl_->core.end_set(); }
void StreamWriter::finish() {
  impl_->core.finish();
  impl_->sink.finish();
}

}  // namespace sfl
