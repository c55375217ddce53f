#pragma once
// One libpq connection to a PostgreSQL database, opened from a URL
// (postgresql://user@host/db?host=/socket/dir, passed to libpq as given), with
// statements whose every value is a parameter ($1, $2, ...), never SQL text.
// Errors name the URL with its password masked, never the password.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stimuli/result.h"

struct pg_conn;
struct pg_result;

namespace plm::schema {

// "postgresql://..." or "postgres://..." (libpq's two URI schemes).
bool is_postgresql_url(const std::string& text);
// The URL with the password of its user part and any password= parameter
// replaced by "***": what logs and error lines show.
std::string mask_password(const std::string& url);

// The values of one statement, in $ order; nullopt is SQL NULL.
class PgParams {
 public:
  PgParams& text(const std::string& s) { v_.emplace_back(s); return *this; }
  // "" is NULL (optional text columns, as in the SQLite layer).
  PgParams& text_or_null(const std::string& s);
  PgParams& number(long long v) { v_.emplace_back(std::to_string(v)); return *this; }
  // Printed with 17 significant digits, so the double reads back exactly.
  PgParams& number(double v);
  PgParams& number(const std::optional<double>& v);
  PgParams& number(const std::optional<long long>& v);
  PgParams& number(const std::optional<int>& v);
  PgParams& null() { v_.emplace_back(std::nullopt); return *this; }
  const std::vector<std::optional<std::string>>& values() const { return v_; }

 private:
  std::vector<std::optional<std::string>> v_;
};

// The rows of a statement's answer, read as text.
class PgRows {
 public:
  explicit PgRows(pg_result* r);
  int size() const;
  bool is_null(int row, int col) const;
  std::string text(int row, int col) const;
  long long int64(int row, int col) const;
  double real(int row, int col) const;
  std::optional<double> opt_real(int row, int col) const;
  std::optional<long long> opt_int64(int row, int col) const;
  std::optional<int> opt_int(int row, int col) const;

 private:
  std::shared_ptr<pg_result> r_;
};

class PgConnection {
 public:
  // Connects (10 s connect timeout unless the URL sets one). Errors: a URL
  // libpq cannot parse, a server that does not answer, a refused login.
  static Result<PgConnection> open(const std::string& url);

  const std::string& name() const { return name_; }  // the masked URL
  // Runs one statement with parameters; `where` names it in errors.
  Result<PgRows> run(const char* sql, const PgParams& params, const std::string& where) const;
  // Runs SQL text without parameters (migrations: several statements).
  Status run_script(const char* sql, const std::string& where) const;
  // False once the server has gone (a restart, a dropped connection).
  bool alive() const;
  // Connects again with the same parameters (after a server restart); true when connected.
  bool reconnect();

 private:
  PgConnection(pg_conn* c, std::string name);
  struct Close { void operator()(pg_conn* c) const; };
  std::unique_ptr<pg_conn, Close> conn_;
  std::string name_;
};

}  // namespace plm::schema
