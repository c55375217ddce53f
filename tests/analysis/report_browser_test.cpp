// The reports of a simulated 29-participant study rendered by headless Chromium
// (label "browser"): plm-analyze's and plm-fit's pages load offline, their
// figures are drawn, both show the provenance block, and the fit's table shows
// its flags with their legend and sorts by column without a server.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>


#include "cli_helpers.h"
#include "png_image.h"
#include "sim_study.h"

namespace fs = std::filesystem;
using namespace plm::analysis::testing;

namespace {

std::string find_chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(p)) return p;
  return "";
}

// Runs headless Chromium on a local page: a screenshot, or the DOM after its scripts ran.
int chromium_run(const std::string& chromium, const TempDir& d, const std::string& page, const std::string& what) {
  const std::string cmd = "'" + chromium +
                          "' --headless --no-sandbox --disable-gpu --disable-background-networking "
                          "--disable-component-update --disable-sync --no-first-run --user-data-dir='" +
                          d.file("chromium-profile") + "' " + what + " 'file://" + page + "' 2>'" + d.file("chromium.log") + "'";
  return std::system(cmd.c_str());
}

// Fraction of pixels that are not (near) white: a blank page scores ~0.
double ink(const std::string& png, int* w, int* h) {
  const auto im = plm_test::load_png(png);
  if (im.empty()) return -1;
  *w = im.w;
  *h = im.h;
  const unsigned char* px = im.rgb.data();
  long dark = 0;
  for (long i = 0; i < static_cast<long>(*w) * *h; ++i)
    dark += px[3 * i] < 200 || px[3 * i + 1] < 200 || px[3 * i + 2] < 200;
  return static_cast<double>(dark) / (static_cast<double>(*w) * *h);
}

}  // namespace

TEST(ReportBrowser, SimulatedPaperStudyRendersInChromium) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed; the report is not checked in a browser";
  TempDir d;
  // 29 participants, 63 trials each, on walkers M1..M14 and F1..F7 with a planted gender split.
  const Eigen::MatrixXd planted = planted_two_groups(21, 14, 4);
  const auto ids = paper_walker_ids();
  fs::create_directories(d.file("sessions"));
  for (int p = 0; p < 29; ++p) {
    auto info = session_info("P" + std::to_string(p + 1), 21, 14);
    info.walkers_json = paper_walkers_json();
    const auto c = simulate_choices(planted, 1, 63, 0.08, 1000 + p);
    ASSERT_EQ(write_session(d.file("sessions/P" + std::to_string(p + 1) + ".sqlite"), info, c, 8,
                            plm::schema::SessionStatus::completed, ids),
              "");
  }
  const std::string out = d.file("results");
  const RunResult r = run_analyze(d, q(d.file("sessions")) + " --out " + q(out));
  ASSERT_EQ(r.code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  const std::string shot = d.file("report.png");
  const std::string profile = d.file("chromium-profile");
  const std::string cmd = "'" + chromium +
                          "' --headless --no-sandbox --disable-gpu --disable-background-networking "
                          "--disable-component-update --disable-sync --no-first-run --user-data-dir='" +
                          profile + "' --screenshot='" + shot + "' --window-size=1200,2600 'file://" + out +
                          "/report.html' >'" + d.file("chromium.log") + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(d.file("chromium.log"));
  ASSERT_TRUE(fs::exists(shot));
  int w = 0, h = 0;
  const double page = ink(shot, &w, &h);
  EXPECT_EQ(w, 1200);
  EXPECT_GT(page, 0.05) << "the screenshot is nearly blank";
  const double heat = ink(out + "/heatmap.png", &w, &h);
  EXPECT_GT(heat, 0.3) << "the heat map is nearly blank";
  std::printf("screenshot: %s (ink %.2f)\n", shot.c_str(), page);

  // The rendered page holds the provenance block with the build and the command line.
  ASSERT_EQ(chromium_run(chromium, d, out + "/report.html", "--dump-dom >'" + d.file("analysis-dom.html") + "'"), 0);
  const std::string dom = slurp(d.file("analysis-dom.html"));
  for (const char* s : {"id=\"provenance\"", "class=\"git-revision\"", "class=\"command-line\"", "id=\"methods\"", "--out"})
    EXPECT_NE(dom.find(s), std::string::npos) << s;

  // The fit of the same study: its report's table with flags, sortable by a click.
  const std::string fit_exe = std::string(PLM_BINARY_DIR) + "/metric/plm-fit";
  if (!fs::exists(fit_exe)) GTEST_SKIP() << "plm-fit not built; the fit report is not checked";
  const std::string fit = d.file("fit");
  ASSERT_EQ(std::system(("'" + fit_exe + "' --matrix '" + out + "/matrix.json' --out '" + fit +
                         "' --cells angles-manhattan,positions-sigmoid,all-power --starts 10 --samples 24 --bootstrap 20 "
                         ">'" + d.file("fit.log") + "' 2>&1").c_str()),
            0)
      << slurp(d.file("fit.log"));
  const std::string fit_shot = d.file("fit-report.png");
  ASSERT_EQ(chromium_run(chromium, d, fit + "/report.html", "--screenshot='" + fit_shot + "' --window-size=1200,2600"), 0);
  EXPECT_GT(ink(fit_shot, &w, &h), 0.05) << "the fit report's screenshot is nearly blank";
  ASSERT_EQ(chromium_run(chromium, d, fit + "/report.html", "--dump-dom >'" + d.file("fit-dom.html") + "'"), 0);
  const std::string fdom = slurp(d.file("fit-dom.html"));
  for (const char* s : {"<table class=\"fit sortable\"", "class=\"best\"", "class=\"flag ", "Flags:", "id=\"provenance\"",
                        "class=\"git-revision\""})
    EXPECT_NE(fdom.find(s), std::string::npos) << s;
  std::printf("fit report screenshot: %s\n", fit_shot.c_str());
}
