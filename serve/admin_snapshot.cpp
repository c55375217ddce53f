#include "serve/admin_snapshot.h"

#include <sqlite3.h>

#include <unistd.h>

#include <filesystem>
#include <memory>

#include "schema/session_db.h"
#include "schema/session_storage.h"

namespace plm::serve {
namespace {

struct CloseDb {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
using DbHandle = std::unique_ptr<sqlite3, CloseDb>;

InputError failure(const std::string& path, const std::string& what, sqlite3* db) {
  return InputError{path, "", what + ": " + (db ? sqlite3_errmsg(db) : "out of memory")};
}

}  // namespace

Result<std::string> session_snapshot(const std::string& path) {
  auto src = schema::SessionDb::open_read_only(path);
  if (!src) return src.error();
  sqlite3* raw = nullptr;
  if (sqlite3_open_v2(":memory:", &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    DbHandle close_it(raw);
    return failure(path, "cannot open a copy in memory", raw);
  }
  DbHandle copy(raw);
  // One step over all pages: the source is read in one read transaction, so
  // the copy is one committed state even while the server appends attempts.
  sqlite3_backup* b = sqlite3_backup_init(copy.get(), "main", src->handle(), "main");
  if (!b) return failure(path, "cannot start the backup", copy.get());
  const int step = sqlite3_backup_step(b, -1);
  sqlite3_backup_finish(b);
  if (step != SQLITE_DONE) return failure(path, "backup failed", copy.get());
  sqlite3_int64 size = 0;
  unsigned char* bytes = sqlite3_serialize(copy.get(), "main", &size, 0);
  if (!bytes) return failure(path, "cannot serialise the copy", copy.get());
  std::string out(reinterpret_cast<const char*>(bytes), size_t(size));
  sqlite3_free(bytes);
  return out;
}

Result<std::optional<std::string>> database_session_snapshot(const std::string& url, const std::string& participant) {
  auto db = schema::open_storage_read_only(url);
  if (!db) return db.error();
  auto uuids = (*db)->session_uuids();
  if (!uuids) return uuids.error();
  std::string uuid;
  for (const std::string& u : *uuids) {
    auto info = (*db)->session(u);
    if (!info) return info.error();
    if (info->participant == participant) uuid = u;
  }
  if (uuid.empty()) return std::optional<std::string>();
  // A fresh name in the temporary folder (mkstemp), removed so that
  // create_empty makes the file, then removed again with its -wal and -shm.
  namespace fs = std::filesystem;
  std::string path = (fs::temp_directory_path() / "plm-serve-copy-XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  if (fd < 0) return InputError{path, "", "cannot make a temporary file for the copy"};
  ::close(fd);
  std::error_code ec;
  fs::remove(path, ec);
  auto remove_copy = [&] {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix, ec);
  };
  Result<std::string> bytes = InputError{path, "", "not copied"};
  {
    auto target = schema::SessionDb::create_empty(path);
    if (!target) return target.error();
    if (auto copied = target->copy_session_from(**db, uuid); !copied) {
      remove_copy();
      return copied.error();
    }
  }
  bytes = session_snapshot(path);
  remove_copy();
  if (!bytes) return bytes.error();
  return std::optional<std::string>(std::move(*bytes));
}

}  // namespace plm::serve
