// SPDX-License-Identifier: GPL-3.0-or-later
#include "vox/core/file.hpp"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <string>

#include "detail/reporter.hpp"
#include "vox/core/error.hpp"

namespace vox {

namespace fs = std::filesystem;

namespace {

using detail::Reporter;

// --- the registry of live temporary files (read by the signal handler) ------------------------

/// One temporary path. state: 0 free, 1 being filled, 2 live (the handler unlinks it).
struct Slot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
constexpr std::size_t kSlots = 64;
std::array<Slot, kSlots> g_slots;

/// A slot holding `path`, -1 when the registry is full or the path too long (the file is then
/// not removed on a signal; everything else works as before).
int register_temporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(2);
      return static_cast<int>(i);
    }
  }
  return -1;
}

void unregister_temporary(int& slot) {
  if (slot >= 0) g_slots[static_cast<std::size_t>(slot)].state.store(0);
  slot = -1;
}

/// Async-signal-safe: unlink every live temporary file.
void remove_temporaries() {
  for (auto& s : g_slots)
    if (s.state.load() == 2) ::unlink(s.path);
}

// --- signals --------------------------------------------------------------------------------

std::atomic<int> g_defer{0};
volatile std::sig_atomic_t g_signal = 0;
static_assert(std::atomic<int>::is_always_lock_free);

[[noreturn]] void die_by(int sig) {
  remove_temporaries();
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  sigset_t set;
  ::sigemptyset(&set);
  ::sigaddset(&set, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);
  ::_exit(128 + sig);  // not reached
}

void on_signal(int sig) {
  if (g_defer.load() > 0 && g_signal == 0) {
    g_signal = sig;
    return;
  }
  die_by(sig);
}

// --- fault injection ------------------------------------------------------------------------

std::atomic<std::size_t> g_commits{0};

struct Fault {
  std::size_t at = 0;  ///< 0: none
  bool fail = false;   ///< ":fail": throw IoError instead of SIGKILL
};

const Fault& fault() {
  static const Fault f = [] {
    Fault r;
    const char* v = std::getenv("VOX_FAULT_RENAME");
    if (!v || !*v) return r;
    char* end = nullptr;
    const unsigned long long n = std::strtoull(v, &end, 10);
    r.at = static_cast<std::size_t>(n);
    r.fail = end && std::strcmp(end, ":fail") == 0;
    return r;
  }();
  return f;
}

}  // namespace

void install_interrupt_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  ::sigemptyset(&sa.sa_mask);
  ::sigaddset(&sa.sa_mask, SIGINT);
  ::sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = SA_RESTART;
  for (int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    ::sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. started in the background by a shell
    ::sigaction(sig, &sa, nullptr);
  }
}

DeferInterrupts::DeferInterrupts() {
  ++g_defer;
}
DeferInterrupts::~DeferInterrupts() {
  --g_defer;
}

int interrupt_requested() {
  return g_signal;
}

void finish_interrupt() {
  if (g_signal != 0) die_by(g_signal);
}

std::size_t commit_count() {
  return g_commits.load();
}

// --- the writer -----------------------------------------------------------------------------

AtomicFileWriter::AtomicFileWriter(fs::path path) : m_path(std::move(path)) {
  const Reporter fail{m_path};
  m_tmp = m_path.string() + ".tmp-XXXXXX";
  // No signal between creating the file and registering it (in this thread).
  sigset_t block, old;
  ::sigemptyset(&block);
  ::sigaddset(&block, SIGINT);
  ::sigaddset(&block, SIGTERM);
  ::pthread_sigmask(SIG_BLOCK, &block, &old);
  m_fd = ::mkstemp(m_tmp.data());
  const int err = errno;
  if (m_fd >= 0) m_slot = register_temporary(m_tmp);
  ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (m_fd < 0) fail.io(std::string("cannot create a temporary file: ") + std::strerror(err));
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
  unregister_temporary(m_slot);
}

void AtomicFileWriter::abandon(const std::string& what) {
  const int err = errno;
  if (m_fd >= 0) ::close(m_fd);
  m_fd = -1;
  ::unlink(m_tmp.c_str());
  unregister_temporary(m_slot);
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
    unregister_temporary(m_slot);
    fail.io(std::string("close failed: ") + std::strerror(err));
  }
  const std::size_t n = ++g_commits;
  if (fault().at != 0 && n == fault().at) {
    if (!fault().fail) ::kill(::getpid(), SIGKILL);
    ::unlink(m_tmp.c_str());
    unregister_temporary(m_slot);
    fail.io("injected fault (VOX_FAULT_RENAME=" + std::to_string(n) + ":fail)");
  }
  std::error_code ec;
  fs::rename(m_tmp, m_path, ec);
  unregister_temporary(m_slot);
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
