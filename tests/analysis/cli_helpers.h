#pragma once
// Running the real plm-analyze executable from tests.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "schema/session_db.h"

namespace plm::analysis::testing {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() / ("plm-analysis-cli-" + schema::new_uuid());
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    if (std::getenv("PLM_KEEP_TEST_OUTPUT")) return;
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs `PLM_BINARY_DIR/analysis/plm-analyze args` (args already shell-quoted).
inline RunResult run_analyze(const TempDir& d, const std::string& args) {
  const std::string exe = std::string(PLM_BINARY_DIR) + "/analysis/plm-analyze";
  const std::string o = d.file("stdout.txt"), e = d.file("stderr.txt");
  const int st = std::system(("'" + exe + "' " + args + " >'" + o + "' 2>'" + e + "'").c_str());
  RunResult r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

inline std::string q(const std::string& s) { return "'" + s + "'"; }

}  // namespace plm::analysis::testing
