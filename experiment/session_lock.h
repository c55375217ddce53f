#pragma once
// One writer per session database: plm-experiment holds an exclusive lock on
// FILE.lock for the life of a session, so a second process on the same --db
// is refused (naming the running one) instead of marking the live session
// crashed. The lock is flock(2): the kernel drops it when the process dies,
// so a kill -9 never leaves a stale lock, only a stale (harmless) file.
#include <string>

#include "stimuli/result.h"

namespace plm::experiment {

class SessionLock {
 public:
  // Takes the lock of `db_path` (creating FILE.lock with this process's pid,
  // host and start time), or fails naming the process that holds it.
  static Result<SessionLock> acquire(const std::string& db_path);
  // No lock file: the session's storage holds the one-writer lock itself (a
  // PostgreSQL advisory lock on the session's connection, schema/pg_session_db.h).
  static SessionLock held_by_storage() { return SessionLock(-1, ""); }
  // The lock file of `db_path`.
  static std::string lock_path(const std::string& db_path) { return db_path + ".lock"; }

  SessionLock(SessionLock&&) noexcept;
  SessionLock& operator=(SessionLock&&) = delete;
  ~SessionLock();  // removes the lock file, then releases the lock

 private:
  SessionLock(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
};

}  // namespace plm::experiment
