#include "analysis/session_merge.h"

#include "analysis/session_loader.h"
#include "schema/session_db.h"
#include "schema/session_storage.h"

namespace plm::analysis {

Result<MergeReport> merge_sessions(const std::vector<std::string>& inputs, const std::string& out) {
  // Validate everything first so a bad input leaves no half-written output.
  auto study = load_study(inputs);
  if (!study) return study.error();
  // The inputs as given (a URL with its password, which the study's names mask).
  auto files = expand_inputs(inputs);
  if (!files) return files.error();
  for (const std::string& f : *files)
    if (f == out) return InputError{out, "", "the merged file cannot also be an input"};
  auto target = schema::SessionDb::create_empty(out);
  if (!target) return target.error();
  MergeReport r;
  for (const std::string& f : *files) {
    auto db = schema::open_storage_read_only(f);
    if (!db) return db.error();
    auto uuids = (*db)->session_uuids();
    if (!uuids) return uuids.error();
    // A session already in the target (given twice) is skipped: it counts once.
    for (const std::string& u : *uuids)
      if (auto s = target->copy_session_from(**db, u); !s) return s.error();
    ++r.files;
  }
  auto uuids = target->session_uuids();
  if (!uuids) return uuids.error();
  r.sessions = static_cast<int>(uuids->size());
  r.warnings = study->warnings;
  return r;
}

}  // namespace plm::analysis
