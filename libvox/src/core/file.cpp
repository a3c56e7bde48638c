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

AtomicFileWriter::AtomicFileWriter(fs::path path) : m_path(std::move(path)) {
  const Reporter fail{m_path};
  m_tmp = m_path.string() + ".tmp-XXXXXX";
  m_fd = ::mkstemp(m_tmp.data());
  if (m_fd < 0) fail.io(std::string("cannot create a temporary file: ") + std::strerror(errno));
  // mkstemp creates mode 0600; give the file the permissions a plain create would have.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(m_fd, 0666 & ~mask) != 0) abandon("cannot set permissions");
}

AtomicFileWriter::~AtomicFileWriter() {
  if (m_fd >= 0) {
    ::close(m_fd);
    ::unlink(m_tmp.c_str());
  }
}

void AtomicFileWriter::abandon(const std::string& what) {
  const int err = errno;
  if (m_fd >= 0) ::close(m_fd);
  m_fd = -1;
  ::unlink(m_tmp.c_str());
  Reporter{m_path}.io(what + ": " + std::strerror(err));
}

void AtomicFileWriter::append(std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(m_fd, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      abandon("write failed");
    }
    done += static_cast<std::size_t>(w);
  }
}

void AtomicFileWriter::commit() {
  const Reporter fail{m_path};
  if (::fsync(m_fd) != 0) abandon("fsync failed");
  const int fd = m_fd;
  m_fd = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(m_tmp.c_str());
    fail.io(std::string("close failed: ") + std::strerror(err));
  }
  std::error_code ec;
  fs::rename(m_tmp, m_path, ec);
  if (ec) {
    ::unlink(m_tmp.c_str());
    fail.io("cannot rename the temporary file into place: " + ec.message());
  }
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  AtomicFileWriter w(path);
  w.append(bytes);
  w.commit();
}

}  // namespace vox
