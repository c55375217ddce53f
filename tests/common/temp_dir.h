#pragma once
// Files of a test: a fresh folder of its own (ctest runs tests in parallel
// processes, so the name holds the pid and a counter), reading a file whole,
// finding a program on PATH.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

namespace plm_test {

// A folder under the system's temp folder, removed with everything in it at
// the end of the test (kept when PLM_KEEP_TEST_DIR is set, to look at).
struct TempDir {
  std::filesystem::path dir;
  explicit TempDir(const std::string& prefix = "plm-test") {
    static std::atomic<unsigned> counter{0};
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    dir = std::filesystem::temp_directory_path() /
          (prefix + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + "-" + std::to_string(now));
    std::filesystem::create_directories(dir);
  }
  ~TempDir() {
    if (std::getenv("PLM_KEEP_TEST_DIR")) return;
    std::error_code ec;
    // A test may have made the folder read-only; give it back so it can go.
    std::filesystem::permissions(dir, std::filesystem::perms::owner_all, std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(dir, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return (dir / name).string(); }
  // Writes `bytes` to `name` (sub-folders made as needed); returns its path.
  std::string write(const std::string& name, const std::string& bytes) const {
    std::filesystem::create_directories((dir / name).parent_path());
    std::ofstream(file(name), std::ios::binary) << bytes;
    return file(name);
  }
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The full path of an executable on PATH, or "".
inline std::string find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin");
  std::string d;
  while (std::getline(dirs, d, ':'))
    if (!d.empty() && access((d + "/" + name).c_str(), X_OK) == 0) return d + "/" + name;
  return "";
}

}  // namespace plm_test
