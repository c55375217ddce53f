#pragma once
// Running plm-experiment and plm-analyze as a lab does, for the tests of
// demographics, counterbalancing and the per-session CSV: real executables,
// real SQLite files in a temporary folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "schema/session_db.h"

namespace lab {

namespace fs = std::filesystem;

using plm_test::slurp;
using plm_test::TempDir;

inline const std::string kExperiment = PLM_BINARY_DIR "/experiment/plm-experiment";
inline const std::string kAnalyze = PLM_BINARY_DIR "/analysis/plm-analyze";

inline int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

struct Exec {
  int code = -1;
  std::string out, err;
};

// Starts `exe args` with stdout/stderr to files named after `tag` in `t`.
inline pid_t start(const TempDir& t, const std::string& exe, const std::vector<std::string>& args,
                   const std::string& tag) {
  return proc::spawn(exe, args, t.file(tag + ".out"), t.file(tag + ".err"));
}

inline Exec finish(const TempDir& t, pid_t pid, const std::string& tag) {
  Exec r;
  r.code = pid > 0 ? proc::wait_exit(pid) : -1;
  r.out = slurp(t.file(tag + ".out"));
  r.err = slurp(t.file(tag + ".err"));
  return r;
}

inline Exec run(const TempDir& t, const std::string& exe, const std::vector<std::string>& args) {
  return finish(t, start(t, exe, args, "run"), "run");
}

inline Exec experiment(const TempDir& t, const std::vector<std::string>& args) { return run(t, kExperiment, args); }
inline Exec analyze(const TempDir& t, const std::vector<std::string>& args) { return run(t, kAnalyze, args); }

// A simulated participant who never times out (so the first `trials` screens
// of the plan are the answered ones), with its own seed derived from the session's.
inline std::string punctual_observer(const TempDir& t, const std::string& extra = "") {
  return t.write("punctual-observer.json",
                 R"({"truth": {"kind": "style"}, "timeout_rate": 0, "rt_log_mean": 0.5, "rt_log_sd": 0.2)" +
                     (extra.empty() ? "" : ", " + extra) + "}");
}

}  // namespace lab
