#include "schema/session_storage.h"

#include "schema/pg_session_db.h"
#include "schema/session_db.h"

namespace plm::schema {

Result<std::unique_ptr<SessionStorage>> open_storage_read_only(const std::string& path_or_url) {
  if (is_postgresql_url(path_or_url)) {
    auto pg = PgSessionDb::open_read_only(path_or_url);
    if (!pg) return pg.error();
    return std::unique_ptr<SessionStorage>(std::make_unique<PgSessionDb>(std::move(*pg)));
  }
  auto db = SessionDb::open_read_only(path_or_url);
  if (!db) return db.error();
  return std::unique_ptr<SessionStorage>(std::make_unique<SessionDb>(std::move(*db)));
}

std::string storage_display_name(const std::string& path_or_url) {
  return is_postgresql_url(path_or_url) ? mask_password(path_or_url) : path_or_url;
}

}  // namespace plm::schema
