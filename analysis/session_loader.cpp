#include "analysis/session_loader.h"

#include <algorithm>
#include <optional>
#include <thread>
#include <filesystem>
#include <map>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "schema/pg_connection.h"
#include "schema/session_storage.h"
#include "stimuli/parallel.h"

namespace plm::analysis {
namespace fs = std::filesystem;

Result<std::vector<std::string>> expand_inputs(const std::vector<std::string>& inputs) {
  if (inputs.empty()) return InputError{"", "", "no session databases given"};
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    std::error_code ec;
    // A PostgreSQL URL (every session of an online study) is one input, as a file is.
    if (schema::is_postgresql_url(in) || !fs::is_directory(in, ec)) {
      files.push_back(in);
      continue;
    }
    std::vector<std::string> found;
    for (auto it = fs::recursive_directory_iterator(in, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      if (it->is_regular_file(ec) && it->path().extension() == ".sqlite") found.push_back(it->path().string());
    if (ec) return InputError{in, "", "cannot list folder (" + ec.message() + ")"};
    if (found.empty()) return InputError{in, "", "no session databases (*.sqlite) in this folder"};
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

namespace {

// Walker ids and labels from the session's walker metadata (a JSON array of objects).
Result<std::vector<WalkerInfo>> parse_walkers(const std::string& file, const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_array()) return InputError{file, "session walkers", "not a JSON array of walkers"};
  std::vector<WalkerInfo> w;
  for (size_t i = 0; i < j.size(); ++i) {
    const auto& e = j[i];
    if (!e.is_object() || !e.contains("id") || !e["id"].is_string())
      return InputError{file, "session walkers[" + std::to_string(i) + "]", "walker without a string id"};
    WalkerInfo wi{e["id"].get<std::string>(), ""};
    if (e.contains("label") && e["label"].is_string()) wi.label = e["label"].get<std::string>();
    w.push_back(wi);
  }
  return w;
}

// A trial answered twice would count twice (and, holding more attempts, win
// over a clean copy of the session), so such a session is refused as damaged.
Status check_answered_once(const std::string& file, const std::string& uuid,
                           const std::vector<schema::AttemptRecord>& rows) {
  std::map<std::pair<bool, int>, int> answered_at;  // (practice, trial) -> attempt
  for (const schema::AttemptRecord& a : rows) {
    if (a.outcome != schema::Outcome::answered) continue;
    auto [it, first] = answered_at.emplace(std::make_pair(a.practice, a.trial), a.attempt);
    if (first) continue;
    const std::string trial = std::string(a.practice ? "practice " : "") + "trial " + std::to_string(a.trial);
    return InputError{file, "session " + uuid + " " + trial,
                      "damaged session: " + trial + " is answered twice (attempts " + std::to_string(it->second) +
                          " and " + std::to_string(a.attempt) + ")"};
  }
  return Ok{};
}

struct RawSession {
  schema::SessionInfo info;
  std::vector<schema::AttemptRecord> attempts;
};

// Everything in one database file, or the first problem with it.
struct RawFile {
  std::optional<InputError> error;
  std::vector<RawSession> sessions;
};

RawFile read_file(const std::string& file) {
  RawFile out;
  auto db = schema::open_storage_read_only(file);
  if (!db) return {db.error(), {}};
  auto uuids = (*db)->session_uuids();
  if (!uuids) return {uuids.error(), {}};
  if (uuids->empty())
    return {InputError{schema::storage_display_name(file), "session", "the database holds no session"}, {}};
  for (const std::string& u : *uuids) {
    auto info = (*db)->session(u);
    if (!info) return {info.error(), {}};
    auto rows = (*db)->attempts(u);
    if (!rows) return {rows.error(), {}};
    out.sessions.push_back({std::move(*info), std::move(*rows)});
  }
  return out;
}

struct Loader {
  Study study;
  std::unordered_map<std::string, int> walker_index;
  std::unordered_map<std::string, size_t> session_index;  // uuid -> position in study.sessions
  std::map<std::string, std::vector<std::string>> files_by_hash;
  std::vector<std::string> hash_order;

  int walker(const std::string& id) {
    auto it = walker_index.find(id);
    if (it != walker_index.end()) return it->second;
    // Not in the set's metadata: keep it (the data is what was shown) but say so.
    const int k = static_cast<int>(study.walkers.size());
    study.walkers.push_back({id, ""});
    walker_index.emplace(id, k);
    study.warnings.push_back("walker " + id + " appears in trials but not in the stimulus set's walker list");
    return k;
  }

  Status add_session(const std::string& file, RawSession&& raw) {
    if (auto ok = check_answered_once(file, raw.info.uuid, raw.attempts); !ok) return ok;
    auto info = std::move(raw.info);
    const std::string uuid = info.uuid;
    auto& hf = files_by_hash[info.stimulus_set_hash];
    if (hf.empty()) hash_order.push_back(info.stimulus_set_hash);
    if (hf.empty() || hf.back() != file) hf.push_back(file);
    if (study.walkers.empty() && study.sessions.empty()) {
      auto w = parse_walkers(file, info.walkers_json);
      if (!w) return w.error();
      for (const auto& wi : *w) {
        if (walker_index.count(wi.id)) return InputError{file, "session walkers", "walker id " + wi.id + " repeats"};
        walker_index.emplace(wi.id, static_cast<int>(study.walkers.size()));
        study.walkers.push_back(wi);
      }
      study.stimulus_set_hash = info.stimulus_set_hash;
      study.stimulus_set_name = info.stimulus_set_name;
    } else {
      info.walkers_json.clear();  // same set: the first session's copy serves
    }
    const std::vector<schema::AttemptRecord>* rows = &raw.attempts;
    SessionEntry s;
    s.file = file;
    s.info = std::move(info);
    s.attempts.reserve(rows->size());
    for (const schema::AttemptRecord& a : *rows) {
      AttemptRow r;
      r.practice = a.practice;
      r.trial = a.trial;
      r.attempt = a.attempt;
      r.outcome = a.outcome;
      for (int k = 0; k < 4; ++k) r.walkers[k] = static_cast<std::int16_t>(walker(a.walkers[k]));
      if (a.outcome == schema::Outcome::answered) {
        r.chosen_1 = static_cast<std::int16_t>(walker(a.chosen_1));
        r.chosen_2 = static_cast<std::int16_t>(walker(a.chosen_2));
        const bool on_screen = std::count(r.walkers.begin(), r.walkers.end(), r.chosen_1) == 1 &&
                               std::count(r.walkers.begin(), r.walkers.end(), r.chosen_2) == 1 &&
                               r.chosen_1 != r.chosen_2;
        if (!on_screen)
          return InputError{file, "session " + uuid + " trial " + std::to_string(a.trial) + " attempt " +
                                      std::to_string(a.attempt),
                            "chosen pair " + a.chosen_1 + "," + a.chosen_2 + " is not two of the walkers shown"};
      }
      r.first_click_s = a.first_click_s ? static_cast<float>(*a.first_click_s) : -1.f;
      r.second_click_s = a.second_click_s ? static_cast<float>(*a.second_click_s) : -1.f;
      r.frames_dropped = a.frames_dropped;
      r.input_method = a.input_method;
      s.attempts.push_back(std::move(r));
    }
    auto seen = session_index.find(uuid);
    if (seen == session_index.end()) {
      session_index.emplace(uuid, study.sessions.size());
      study.sessions.push_back(std::move(s));
      return Ok{};
    }
    // The same session twice (a copy, or a merged file holding it): count it once.
    SessionEntry& kept = study.sessions[seen->second];
    std::string w = "session " + uuid + " is in both " + kept.file + " and " + file + "; counted once";
    if (s.attempts.size() > kept.attempts.size()) {
      w += " (using " + file + ", which holds more attempts)";
      kept = std::move(s);
    }
    study.warnings.push_back(w);
    return Ok{};
  }
};

}  // namespace

Result<Study> load_study(const std::vector<std::string>& inputs) {
  auto files = expand_inputs(inputs);
  if (!files) return files.error();
  Loader L;
  // Opening a database costs mostly file-system work, so files are read by a
  // few threads in batches; they are then merged in input order on this
  // thread, which keeps the result and the first error reported deterministic
  // and the memory bounded by one batch.
  const size_t threads = std::clamp<size_t>(std::thread::hardware_concurrency(), 1, 8);
  const size_t batch = 64 * threads;
  for (size_t b0 = 0; b0 < files->size(); b0 += batch) {
    const size_t b1 = std::min(files->size(), b0 + batch);
    std::vector<RawFile> raw(b1 - b0);
    parallel_for(static_cast<int>(b1 - b0), static_cast<int>(threads),
                 [&](int i, int) { raw[i] = read_file((*files)[b0 + i]); });
    for (size_t i = b0; i < b1; ++i) {
      RawFile& r = raw[i - b0];
      if (r.error) return *r.error;
      // A URL is shown (reports, provenance, warnings) with its password masked.
      const std::string name = schema::storage_display_name((*files)[i]);
      for (RawSession& s : r.sessions)
        if (auto st = L.add_session(name, std::move(s)); !st) return st.error();
      r.sessions.clear();
      r.sessions.shrink_to_fit();
      L.study.files.push_back(name);
    }
  }
  if (L.hash_order.size() > 1) {
    // One line naming every set and its files, so the user sees what to split.
    std::string msg = "mixed stimulus sets (" + std::to_string(L.hash_order.size()) + "):";
    for (size_t h = 0; h < L.hash_order.size(); ++h) {
      const auto& fl = L.files_by_hash[L.hash_order[h]];
      msg += (h ? "; " : " ") + L.hash_order[h].substr(0, 12) + " in ";
      for (size_t i = 0; i < fl.size(); ++i) msg += (i ? ", " : "") + fl[i];
    }
    return InputError{L.files_by_hash[L.hash_order[1]].front(), "stimulus_set_hash", msg};
  }
  return std::move(L.study);
}

}  // namespace plm::analysis
