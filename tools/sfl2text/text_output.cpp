#include "text_output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "sfl/error.h"

namespace sfl2text {

void write_text(const std::filesystem::path& path, const std::string& text) {
  if (path == "-") {
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size())
      throw sfl::Error("<stdout>", sfl::Error::kNoOffset, "write failed");
    std::fflush(stdout);
    return;
  }
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  std::string leaf(".");
  leaf.append(path.filename().string()).append(".tmpXXXXXX");
  std::string tmp = (dir / leaf).string();
  int fd = ::mkstemp(tmp.data());
  if (fd < 0)
    throw sfl::Error(path.string(), sfl::Error::kNoOffset,
                     std::string("cannot create a temporary file: ") + std::strerror(errno));
  ::fchmod(fd, 0644);
  std::size_t done = 0;
  while (done < text.size()) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw sfl::Error(path.string(), done, std::string("write failed: ") + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    int err = errno;
    ::unlink(tmp.c_str());
    throw sfl::Error(path.string(), sfl::Error::kNoOffset,
                     std::string("cannot write: ") + std::strerror(err));
  }
}

}  // namespace sfl2text
