#pragma once
// Runs the real executables the way a lab would, from a scratch folder.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace plm::e2e {

namespace fs = std::filesystem;

// The pipeline tests' small input files.
inline const std::string kData = std::string(PLM_SOURCE_DIR) + "/tests/e2e/data";

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string tool(const std::string& name) {
  static const std::map<std::string, std::string> dirs = {
      {"plm-stimuli", "stimuli"}, {"plm-experiment", "experiment"},
      {"plm-analyze", "analysis"}, {"plm-fit", "metric"}};
  return std::string(PLM_BINARY_DIR) + "/" + dirs.at(name) + "/" + name;
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `command` through the shell; stdout and stderr are captured to files.
inline RunResult run(const std::string& command, const fs::path& dir) {
  const fs::path out = dir / ".out", err = dir / ".err";
  const std::string full = "cd '" + dir.string() + "' && " + command + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(full.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

inline nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p)); }

// A fresh folder under the build tree, removed at the end of the test.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(fs::path(PLM_BINARY_DIR) / "e2e-scratch" / name) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) fs::remove_all(path_);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

#define ASSERT_RAN(r) ASSERT_EQ((r).exit_code, 0) << "stdout:\n" << (r).out << "\nstderr:\n" << (r).err

}  // namespace plm::e2e
