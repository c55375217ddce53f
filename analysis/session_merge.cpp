#include "analysis/session_merge.h"

#include "analysis/session_loader.h"
#include "schema/session_db.h"

namespace plm::analysis {

Result<MergeReport> merge_sessions(const std::vector<std::string>& inputs, const std::string& out) {
  // Validate everything first so a bad input leaves no half-written output.
  auto study = load_study(inputs);
  if (!study) return study.error();
  for (const std::string& f : study->files)
    if (f == out) return InputError{out, "", "the merged file cannot also be an input"};
  auto target = schema::SessionDb::create_empty(out);
  if (!target) return target.error();
  MergeReport r;
  for (const std::string& f : study->files) {
    auto db = schema::SessionDb::open_read_only(f);
    if (!db) return db.error();
    if (auto s = db->copy_into(*target); !s) return s.error();
    ++r.files;
  }
  auto uuids = target->session_uuids();
  if (!uuids) return uuids.error();
  r.sessions = static_cast<int>(uuids->size());
  r.warnings = study->warnings;
  return r;
}

}  // namespace plm::analysis
