// plm-experiment --check on a real display (run under xvfb-run with Mesa's
// software OpenGL), as a lab runs it before a session: the table's rows, the
// exit code, a failing threshold naming its check; and the same measurements
// stored at the start of a session.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "process.h"
#include "schema/session_db.h"

namespace fs = std::filesystem;

namespace {

const std::string kExe = PLM_BINARY_DIR "/experiment/plm-experiment";
using plm_test::slurp;
using plm_test::TempDir;

bool have_display() { return std::getenv("DISPLAY") != nullptr; }

const char* kRows[] = {"display",        "monitor",       "resolution",    "refresh_rate",
                       "vsync",          "frame_time",    "dropped_frames", "input_latency",
                       "stimulus_size",  "disk_space",    "database_writable", "file_system"};

// Thresholds an Xvfb with a software renderer on a busy machine meets: no
// vsync (frames paced in software, as slow as the renderer on a loaded
// machine), slow frames; half a second per measurement.
std::string relaxed(const std::string& refresh_tolerance = "0.5", const std::string& extra = "") {
  return R"({"window_width": 640, "window_height": 360,
    "check": {"duration_s": 0.5, "require_vsync": false, "max_frame_time_ms": 1000, "max_dropped_frames": 1000,
              "max_input_latency_ms": 1000, "allow_volatile_fs": true, "refresh_tolerance": )" +
         refresh_tolerance + extra + "}}";
}

// The table line of check `name` ("" when missing).
std::string row(const std::string& out, const std::string& name) {
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(name + " ", 0) == 0) return line;
  return "";
}

std::string result_of(const std::string& line) { return line.substr(line.find_last_of(' ') + 1); }

struct Outcome {
  int code = -1;
  std::string out, err;
};

Outcome run(const TempDir& t, const std::vector<std::string>& args, const proc::Options& o = {}) {
  const pid_t pid = proc::spawn(kExe, args, t.file("out"), t.file("err"), o);
  Outcome r;
  r.code = proc::wait_exit(pid);
  r.out = slurp(t.file("out"));
  r.err = slurp(t.file("err"));
  return r;
}

}  // namespace

TEST(GlCheck, PrintsEveryRowAndExitsZeroWhenEveryCheckPasses) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  TempDir t;
  const Outcome r = run(t, {"--check", "--config", t.write("study.json", relaxed()), "--db", t.file("P01.sqlite")});
  std::printf("%s", r.out.c_str());
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.rfind("check ", 0), 0u) << "no header";
  for (const char* name : kRows) {
    const std::string line = row(r.out, name);
    ASSERT_FALSE(line.empty()) << "no row " << name << "\n" << r.out;
    EXPECT_TRUE(result_of(line) == "pass" || result_of(line) == "n/a") << line;
  }
  EXPECT_NE(r.out.find("plm-experiment --check: all 12 checks passed"), std::string::npos);
  // Pixels only (no viewing distance): the size row is informative, not a failure.
  EXPECT_EQ(result_of(row(r.out, "stimulus_size")), "n/a");
  EXPECT_FALSE(fs::exists(t.file("P01.sqlite"))) << "--check must not create the database";
}

TEST(GlCheck, AnImpossibleThresholdFailsWithExitOneNamingTheCheck) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  TempDir t;
  // No refresh rate matches its nominal one exactly; no disk has a petabyte free.
  const std::string study = t.write("study.json", relaxed("0", R"(, "min_free_disk_bytes": 1e15)"));
  const Outcome r = run(t, {"--check", "--config", study, "--db", t.file("P01.sqlite")});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_EQ(result_of(row(r.out, "refresh_rate")), "FAIL") << r.out;
  EXPECT_EQ(result_of(row(r.out, "disk_space")), "FAIL") << r.out;
  EXPECT_EQ(result_of(row(r.out, "vsync")), "pass") << r.out;
  EXPECT_NE(r.out.find("2 of 12 checks failed: refresh_rate, disk_space"), std::string::npos) << r.out;
  // Without a display the display row fails (exit 1), and the folder is still checked.
  proc::Options none;
  none.unset_env = {"DISPLAY", "WAYLAND_DISPLAY"};
  const Outcome n = run(t, {"--check", "--config", t.write("ok.json", relaxed()), "--db", t.file("P01.sqlite")}, none);
  EXPECT_EQ(n.code, 1) << n.out << n.err;
  EXPECT_EQ(result_of(row(n.out, "display")), "FAIL") << n.out;
  EXPECT_EQ(result_of(row(n.out, "disk_space")), "pass") << n.out;
}

TEST(GlCheck, EverySessionStoresTheSameMeasurementsAndTheStimulusSize) {
  if (!have_display()) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  TempDir t;
  const std::string study = t.write("study.json", R"({"trials": 1, "fixation_s": 0.2, "window_width": 640,
    "window_height": 360, "viewing": {"distance_cm": 40, "screen_width_cm": 50, "walker_height_deg": 5,
    "grid_spacing_deg": 7}, "check": {"session_duration_s": 0.3}})");
  const std::string obs = t.write("observer.json", R"({"truth": {"kind": "style"}, "noise_sd": 0.1,
    "lapse_rate": 0, "rt_log_mean": -0.7, "rt_log_sd": 0.1, "timeout_rate": 0, "seed": 3})");
  const std::string db = t.file("S01.sqlite");
  const Outcome r = run(t, {"--participant", "S01", "--db", db, "--config", study, "--simulate", obs});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  auto d = plm::schema::SessionDb::open_read_only(db);
  ASSERT_TRUE(d.ok()) << d.error().to_string();
  const auto checks = *d->checks();
  std::set<std::string> names;
  for (const auto& c : checks) {
    names.insert(c.name);
    EXPECT_FALSE(c.at.empty());
    EXPECT_TRUE(c.result == "pass" || c.result == "fail" || c.result == "n/a") << c.result;
  }
  for (const char* name : kRows) EXPECT_TRUE(names.count(name)) << "not stored: " << name;
  EXPECT_EQ(checks.size(), std::size(kRows));
  const auto size = nlohmann::json::parse(*d->stimulus_size());
  EXPECT_EQ(size["units"], "degrees");
  EXPECT_EQ(size["viewing_distance_cm"], 40.0);
  EXPECT_EQ(size["screen_width_cm"], 50.0);
  EXPECT_EQ(size["screen_width_source"], "config");
  EXPECT_EQ(size["walker_height_deg"], 5.0);
  EXPECT_GT(size["px_per_deg"].get<double>(), 10);
  EXPECT_GT(size["walker_height_px"].get<double>(), 50);
  // The size row agrees with the recorded size.
  for (const auto& c : checks) {
    if (c.name != "stimulus_size") continue;
    ASSERT_TRUE(c.value.has_value());
    EXPECT_NEAR(*c.value, size["walker_height_px"].get<double>(), 1e-6);
  }
}
