#include "experiment/session_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "schema/session_db.h"

namespace plm::experiment {
namespace {

std::string read_all(int fd) {
  std::string text;
  char buf[256];
  ssize_t n;
  if (lseek(fd, 0, SEEK_SET) < 0) return text;
  while ((n = read(fd, buf, sizeof buf)) > 0) text.append(buf, size_t(n));
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

// "pid 1234 on host lab-pc, since 2026-...Z": who holds the lock.
std::string holder_line() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "?");
  return "pid " + std::to_string(getpid()) + " on host " + host + ", since " + schema::utc_now_iso8601() + "\n";
}

// The file we locked is still the one at `path` (not unlinked by a holder
// that ended between our open and our flock).
bool still_linked(int fd, const std::string& path) {
  struct stat a{}, b{};
  return fstat(fd, &a) == 0 && stat(path.c_str(), &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev;
}

}  // namespace

Result<SessionLock> SessionLock::acquire(const std::string& db_path) {
  const std::string path = lock_path(db_path);
  for (int tries = 0; tries < 20; ++tries) {
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return InputError{db_path, "", "cannot create its lock file " + path + ": " + std::strerror(errno)};
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      const std::string holder = read_all(fd);
      close(fd);
      if (e != EWOULDBLOCK) return InputError{db_path, "", "cannot lock " + path + ": " + std::strerror(e)};
      return InputError{db_path, "", "is in use by another plm-experiment (" + (holder.empty() ? "unknown" : holder) +
                                         "); wait for that session to end, or stop it first"};
    }
    if (!still_linked(fd, path)) {
      close(fd);
      continue;
    }
    const std::string line = holder_line();
    if (ftruncate(fd, 0) != 0 || pwrite(fd, line.data(), line.size(), 0) != ssize_t(line.size())) {
      const int e = errno;
      unlink(path.c_str());
      close(fd);
      return InputError{db_path, "", "cannot write its lock file " + path + ": " + std::strerror(e)};
    }
    return SessionLock(fd, path);
  }
  return InputError{db_path, "", "cannot lock " + path + ": it keeps being replaced"};
}

SessionLock::SessionLock(SessionLock&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }

SessionLock::~SessionLock() {
  if (fd_ < 0) return;
  // Unlinked while still held: a waiting process then sees a stale inode and retries.
  unlink(path_.c_str());
  close(fd_);
}

}  // namespace plm::experiment
