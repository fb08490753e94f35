#include "text_output.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace sfl2text {

void print_warning(const char* tool, const sfl::Warning& w) {
  std::fprintf(stderr, "%s: warning: %s\n", tool, w.text().c_str());
}

TextOutput::TextOutput(const std::filesystem::path& path) : buf_(kFlushAt + 4096) {
  if (path != "-") file_.emplace(path);
}

void TextOutput::make_room(std::size_t n) {
  flush();
  if (buf_.size() < n) buf_.resize(n);
}

void TextOutput::write(std::string_view text) {
  char* p = reserve(text.size());
  std::memcpy(p, text.data(), text.size());
  commit(p + text.size());
}

void TextOutput::flush() {
  if (used_ == 0) return;
  if (file_) {
    file_->write(buf_.data(), used_);
  } else {
    const char* p = buf_.data();
    std::size_t n = used_;
    while (n > 0) {
      ssize_t put = ::write(STDOUT_FILENO, p, n);
      if (put < 0 && errno == EINTR) continue;
      if (put <= 0)
        throw sfl::Error(sfl::ErrorKind::Io, "<stdout>", written_,
                         std::string("write failed: ") + std::strerror(put < 0 ? errno : ENOSPC));
      p += put;
      n -= static_cast<std::size_t>(put);
      written_ += static_cast<std::uint64_t>(put);
    }
  }
  used_ = 0;
}

void TextOutput::finish() {
  flush();
  if (file_) file_->commit();
}

}  // namespace sfl2text
