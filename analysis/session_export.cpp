#include "analysis/session_export.h"

#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "analysis/session_loader.h"
#include "schema/session_db.h"
#include "schema/session_storage.h"

namespace plm::analysis {
namespace fs = std::filesystem;
namespace {

bool file_safe(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

struct Planned {
  size_t input;  // index into the opened inputs
  std::string uuid, path;
};

}  // namespace

Result<SessionFilesReport> export_session_files(const std::vector<std::string>& inputs, const std::string& dir) {
  auto study = load_study(inputs);
  if (!study) return study.error();
  auto files = expand_inputs(inputs);
  if (!files) return files.error();
  std::vector<std::unique_ptr<schema::SessionStorage>> opened;
  std::vector<Planned> plan;
  std::set<std::string> seen;
  std::map<std::string, int> per_participant;
  for (const auto& s : study->sessions) ++per_participant[s.info.participant];
  for (const std::string& f : *files) {
    auto db = schema::open_storage_read_only(f);
    if (!db) return db.error();
    auto uuids = (*db)->session_uuids();
    if (!uuids) return uuids.error();
    for (const std::string& u : *uuids) {
      if (!seen.insert(u).second) continue;  // given twice: written once
      auto info = (*db)->session(u);
      if (!info) return info.error();
      const std::string& p = info->participant;
      const std::string stem = !file_safe(p) ? u : per_participant[p] > 1 ? p + "-" + u : p;
      plan.push_back({opened.size(), u, (fs::path(dir) / (stem + ".sqlite")).string()});
    }
    opened.push_back(std::move(*db));
  }
  // Every target is checked before the first is written: nothing is overwritten or half-done.
  std::error_code ec;
  if (!fs::exists(dir, ec) && !fs::create_directory(dir, ec))
    return InputError{dir, "", "cannot create the folder: " + ec.message()};
  if (!fs::is_directory(dir, ec)) return InputError{dir, "", "not a folder"};
  for (const Planned& p : plan)
    if (fs::exists(p.path, ec)) return InputError{p.path, "", "file already exists; export into an empty folder"};
  SessionFilesReport r;
  for (const Planned& p : plan) {
    auto target = schema::SessionDb::create_empty(p.path);
    if (!target) return target.error();
    if (auto s = target->copy_session_from(*opened[p.input], p.uuid); !s) return s.error();
    r.written.push_back(p.path);
  }
  r.sessions = static_cast<int>(r.written.size());
  r.warnings = study->warnings;
  return r;
}

}  // namespace plm::analysis
