#include "experiment/session_csv.h"

#include <filesystem>
#include <fstream>
#include <ostream>

#include "experiment/study_config.h"
#include "schema/tidy_trials.h"

namespace plm::experiment {
namespace fs = std::filesystem;

std::string session_csv_path(const std::string& db_path) {
  fs::path p(db_path);
  if (p.extension() == ".csv" || !p.has_extension()) return db_path + ".csv";
  return p.replace_extension(".csv").string();
}

Result<std::string> write_session_csv(const schema::SessionDb& db, std::string* moved_aside) {
  auto info = db.session(db.session_uuid());
  if (!info) return info.error();
  auto attempts = db.attempts(db.session_uuid());
  if (!attempts) return attempts.error();
  const std::string csv = schema::tidy_session_csv(*info, *attempts);
  const std::string path = session_csv_path(db.path());
  const std::string tmp = path + ".tmp-" + schema::new_uuid().substr(0, 8);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return InputError{path, "", "cannot write the session's CSV (cannot create " + tmp + ")"};
    f.write(csv.data(), static_cast<std::streamsize>(csv.size()));
    f.flush();
    if (!f) {
      std::error_code ec;
      f.close();
      fs::remove(tmp, ec);
      return InputError{path, "", "cannot write the session's CSV (disk full?)"};
    }
  }
  std::error_code ec;
  if (fs::exists(path, ec) || fs::is_symlink(path, ec)) {
    std::string stamp = schema::utc_now_iso8601();
    for (char& ch : stamp)
      if (ch == ':' || ch == '.') ch = '-';
    const std::string aside = path + ".bak-" + stamp;
    fs::rename(path, aside, ec);
    if (ec) {
      fs::remove(tmp, ec);
      return InputError{path, "", "exists and cannot be moved aside to " + aside + ": " + ec.message()};
    }
    if (moved_aside) *moved_aside = aside;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    return InputError{path, "", "cannot write the session's CSV: " + why};
  }
  return path;
}

int finish_session_csv(const schema::SessionDb& db, const StudyConfig& c, std::ostream& out, std::ostream& err) {
  if (!c.session_csv) return 0;
  std::string aside;
  auto w = write_session_csv(db, &aside);
  if (!w) {
    err << "plm-experiment: " << w.error().to_string()
        << "; the database holds every trial (plm-analyze export writes the same table)\n";
    return 1;
  }
  if (!aside.empty()) err << "plm-experiment: moved the old " << *w << " aside to " << aside << "\n";
  out << "trials as CSV (one row per attempt) -> " << *w << "\n";
  return 0;
}

}  // namespace plm::experiment
