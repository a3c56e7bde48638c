// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/core/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "detail/reporter.hpp"
#include "vox/core/error.hpp"

namespace vox {

namespace fs = std::filesystem;

namespace {

using detail::Reporter;

}  // namespace

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  const Reporter fail{path};
  std::string tmp = path.string() + ".tmp-XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) fail.io(std::string("cannot create a temporary file: ") + std::strerror(errno));
  auto abandon = [&](const std::string& what) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    fail.io(what + ": " + std::strerror(err));
  };
  // mkstemp creates mode 0600; give the file the permissions a plain create would have.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0) abandon("cannot set permissions");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      abandon("write failed");
    }
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0) abandon("fsync failed");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail.io(std::string("close failed: ") + std::strerror(err));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    ::unlink(tmp.c_str());
    fail.io("cannot rename the temporary file into place: " + ec.message());
  }
}

}  // namespace vox
