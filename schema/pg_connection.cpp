// libpq behind values: connecting from a URL, parameterised statements, rows
// read as text, errors naming the masked URL.
#include "schema/pg_connection.h"

#include <libpq-fe.h>

#include <cstdio>
#include <cstdlib>

namespace plm::schema {
namespace {

// libpq's messages end in a newline and may run over several lines; an error
// line of ours is one line.
std::string one_line(const char* message) {
  std::string s = message ? message : "";
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  if (s.rfind("ERROR:  ", 0) == 0) s.erase(0, 8);
  return s;
}

// The server's answer to an unreachable or refusing server, kept short.
std::string connect_problem(pg_conn* c) {
  if (!c) return "cannot connect: out of memory";
  return "cannot connect: " + one_line(PQerrorMessage(c));
}

void ignore_notice(void*, const char*) {}

}  // namespace

bool is_postgresql_url(const std::string& text) {
  return text.rfind("postgresql://", 0) == 0 || text.rfind("postgres://", 0) == 0;
}

std::string mask_password(const std::string& url) {
  std::string s = url;
  const size_t scheme = s.find("://");
  if (scheme != std::string::npos) {
    const size_t from = scheme + 3;
    const size_t end = s.find_first_of("/?", from);
    const size_t at = s.rfind('@', end == std::string::npos ? std::string::npos : end);
    if (at != std::string::npos && at >= from) {
      const size_t colon = s.find(':', from);
      if (colon != std::string::npos && colon < at) s.replace(colon + 1, at - colon - 1, "***");
    }
  }
  // A password given as a query parameter (password=...).
  for (size_t q = s.find('?'); q != std::string::npos; q = s.find('&', q + 1)) {
    const size_t key = q + 1;
    if (s.compare(key, 9, "password=") != 0) continue;
    const size_t value = key + 9, stop = s.find('&', value);
    s.replace(value, (stop == std::string::npos ? s.size() : stop) - value, "***");
  }
  return s;
}

PgParams& PgParams::text_or_null(const std::string& s) {
  if (s.empty()) return null();
  return text(s);
}

PgParams& PgParams::number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  v_.emplace_back(b);
  return *this;
}

PgParams& PgParams::number(const std::optional<double>& v) { return v ? number(*v) : null(); }
PgParams& PgParams::number(const std::optional<long long>& v) { return v ? number(*v) : null(); }
PgParams& PgParams::number(const std::optional<int>& v) { return v ? number(static_cast<long long>(*v)) : null(); }

PgRows::PgRows(pg_result* r) : r_(r, PQclear) {}
int PgRows::size() const { return PQntuples(r_.get()); }
bool PgRows::is_null(int row, int col) const { return PQgetisnull(r_.get(), row, col) != 0; }
std::string PgRows::text(int row, int col) const {
  return std::string(PQgetvalue(r_.get(), row, col), size_t(PQgetlength(r_.get(), row, col)));
}
long long PgRows::int64(int row, int col) const { return std::strtoll(PQgetvalue(r_.get(), row, col), nullptr, 10); }
double PgRows::real(int row, int col) const { return std::strtod(PQgetvalue(r_.get(), row, col), nullptr); }
std::optional<double> PgRows::opt_real(int row, int col) const {
  return is_null(row, col) ? std::nullopt : std::optional<double>(real(row, col));
}
std::optional<long long> PgRows::opt_int64(int row, int col) const {
  return is_null(row, col) ? std::nullopt : std::optional<long long>(int64(row, col));
}
std::optional<int> PgRows::opt_int(int row, int col) const {
  return is_null(row, col) ? std::nullopt : std::optional<int>(int(int64(row, col)));
}

void PgConnection::Close::operator()(pg_conn* c) const { PQfinish(c); }

PgConnection::PgConnection(pg_conn* c, std::string name) : conn_(c), name_(std::move(name)) {}

Result<PgConnection> PgConnection::open(const std::string& url) {
  const std::string name = mask_password(url);
  // The URL comes last and is expanded, so whatever it sets wins over these defaults.
  const char* keys[] = {"connect_timeout", "application_name", "dbname", nullptr};
  const char* values[] = {"10", "plm", url.c_str(), nullptr};
  pg_conn* c = PQconnectdbParams(keys, values, 1);
  if (!c || PQstatus(c) != CONNECTION_OK) {
    InputError e{name, "", connect_problem(c)};
    PQfinish(c);
    return e;
  }
  PQsetNoticeProcessor(c, ignore_notice, nullptr);
  return PgConnection(c, name);
}

Result<PgRows> PgConnection::run(const char* sql, const PgParams& params, const std::string& where) const {
  std::vector<const char*> v;
  v.reserve(params.values().size());
  for (const auto& p : params.values()) v.push_back(p ? p->c_str() : nullptr);
  pg_result* r = PQexecParams(conn_.get(), sql, int(v.size()), nullptr, v.data(), nullptr, nullptr, 0);
  PgRows rows(r);
  const ExecStatusType st = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK)
    return InputError{name_, where, one_line(r ? PQresultErrorMessage(r) : PQerrorMessage(conn_.get()))};
  return rows;
}

Status PgConnection::run_script(const char* sql, const std::string& where) const {
  pg_result* r = PQexec(conn_.get(), sql);
  PgRows keep(r);  // cleared when it goes
  const ExecStatusType st = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK)
    return InputError{name_, where, one_line(r ? PQresultErrorMessage(r) : PQerrorMessage(conn_.get()))};
  return Ok{};
}

bool PgConnection::alive() const { return PQstatus(conn_.get()) == CONNECTION_OK; }

bool PgConnection::reconnect() {
  PQreset(conn_.get());
  return alive();
}

}  // namespace plm::schema
