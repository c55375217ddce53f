// plm-serve's page in a real browser: headless Chromium loads it, and a
// participant's clicks (DevTools protocol: Input.dispatchMouseEvent at the
// centres of the rendered quadrants) answer the whole 63-trial study to its
// end screen. The database holds exactly the clicked pairs and the focus loss
// the page reported. Screenshots of a trial and of the fixation screen are
// kept in the build folder (tests/serve/browser-shots/).
//
// The page draws the lab's mannequin: the lab renderer (plm-experiment under
// an X server of the test's own) and the page draw the same trial; their
// figures' silhouettes must overlap, a different phase or walkers must not.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>

#include "png_image.h"
#include "schema/session_db.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;

std::string find_chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(p)) return p;
  return "";
}

std::string driver() { return std::string(PLM_SOURCE_DIR) + "/tests/serve/browser_driver.py"; }

// Runs the driver; its JSON line, or an "error" member naming what failed.
nlohmann::json drive(const std::string& dir, const std::vector<std::string>& args) {
  const pid_t pid = proc::spawn(PLM_PYTHON3, args, dir + "/driver.out", dir + "/driver.err");
  const int rc = proc::wait_exit(pid);
  nlohmann::json r = nlohmann::json::parse(read_file(dir + "/driver.out"), nullptr, false);
  if (rc != 0 || r.is_discarded())
    return {{"error", "driver exit " + std::to_string(rc) + ": " + read_file(dir + "/driver.out") +
                          read_file(dir + "/driver.err")}};
  return r;
}

TEST(ServeBrowser, ChromiumClicksThroughThe63TrialStudyAndTheDatabaseHoldsTheClickedPairs) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed; the page is not checked in a browser";
  const std::string dir = temp_dir("browser");
  const std::string study = dir + "/study.json";
  // A short fixation keeps the 63 trials quick; everything else is the paper's study.
  write_file(study, "{\"trials\": 63, \"fixation_s\": 0.2, \"online\": {\"completion_code\": \"C0MPL3TE\"}}");
  ServerProcess server(dir, {"--config", study, "--db", dir + "/sessions"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const std::string shots = bin_dir() + "/tests/serve/browser-shots";
  fs::create_directories(shots);
  for (const char* f : {"/trial.png", "/fixation.png"}) fs::remove(shots + f);  // not an earlier run's
  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) +
                          "/?PROLIFIC_PID=B01&STUDY_ID=STUDY&SESSION_ID=S1";
  const nlohmann::json r = drive(dir, {driver(), chromium, url, shots, "63", "--pause-at-trial", "5"});
  ASSERT_FALSE(r.contains("error")) << r.dump();
  ASSERT_EQ(r["trials"], 63) << r.dump();
  EXPECT_NE(r["end"].get<std::string>().find("C0MPL3TE"), std::string::npos) << r.dump();
  std::cout << "63 trials clicked in " << r["seconds"].get<double>() << " s\nscreenshots: " << shots
            << "/trial.png " << shots << "/fixation.png\n";

  auto d = plm::schema::SessionDb::open_read_only(dir + "/sessions/B01.sqlite");
  ASSERT_TRUE(d) << d.error().to_string();
  EXPECT_EQ(d->session()->status, plm::schema::SessionStatus::completed);
  const auto rec = *d->attempts();
  ASSERT_EQ(rec.size(), 63u) << "a trial timed out or was recorded twice";
  for (size_t i = 0; i < rec.size(); ++i) {
    const int a = r["clicked"][i][0], b = r["clicked"][i][1];
    EXPECT_EQ(rec[i].trial, int(i) + 1);
    EXPECT_EQ(rec[i].outcome, plm::schema::Outcome::answered) << "trial " << i + 1;
    EXPECT_EQ(rec[i].chosen_1, rec[i].walkers[size_t(a)]) << "trial " << i + 1;
    EXPECT_EQ(rec[i].chosen_2, rec[i].walkers[size_t(b)]) << "trial " << i + 1;
    EXPECT_EQ(rec[i].input_method, "mouse");
    // The response time is the page's own: the two clicks came about 0.1 s apart.
    EXPECT_GT(*rec[i].second_click_s - *rec[i].first_click_s, 0.05);
    EXPECT_GE(rec[i].frames_drawn, 2);  // onset and later frames
  }

  // The focus loss during trial 5, with the page's times of its two events.
  const nlohmann::json pause = r["pause"];
  ASSERT_TRUE(pause.is_object()) << r.dump();
  int found = 0;
  const auto events = *d->events();
  for (const auto& e : events) {
    if (e.kind != "focus_lost" && e.kind != "focus_gained") continue;
    const nlohmann::json detail = nlohmann::json::parse(e.detail, nullptr, false);
    ASSERT_TRUE(detail.is_object()) << e.detail;
    const nlohmann::json& span = pause[e.kind == "focus_lost" ? "lost_ms" : "gained_ms"];
    EXPECT_GE(detail["t_ms"].get<double>(), span[0].get<double>()) << e.detail;
    EXPECT_LE(detail["t_ms"].get<double>(), span[1].get<double>()) << e.detail;
    EXPECT_EQ(detail["screen_id"].get<std::string>().rfind("trial-r5-1-", 0), 0u) << e.detail;
    ++found;
  }
  EXPECT_EQ(found, 2);

  // Screenshots: a trial has the four wooden figures (much more detail than a grey screen).
  ASSERT_TRUE(fs::exists(shots + "/trial.png") && fs::exists(shots + "/fixation.png"));
  EXPECT_GT(fs::file_size(shots + "/trial.png"), 4 * fs::file_size(shots + "/fixation.png"));
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

// A page refused with 429 (the address started too many sessions: a class
// behind one router) waits for the Retry-After and starts its session then,
// instead of showing a final error. Six starts a minute: one token every 10 s,
// all six taken by the test first, so the page's start (a few seconds later)
// is refused and can succeed only once a token is back.
TEST(ServeBrowser, ARateLimitedPageWaitsForRetryAfterAndThenStarts) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed; the page is not checked in a browser";
  const std::string dir = temp_dir("browser-429");
  const std::string study = dir + "/study.json";
  write_file(study, "{\"trials\": 63, \"fixation_s\": 0.2}");
  ServerProcess server(dir, {"--config", study, "--db", dir + "/sessions", "--session-rate", "6"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  // Empty the bucket (an unreadable start takes a token too), and see it empty.
  const auto drained = std::chrono::steady_clock::now();
  for (int k = 0; k < 6; ++k) EXPECT_EQ(post(server.port(), "/api/v1/sessions", nlohmann::json::object()).status, 400);
  ASSERT_EQ(post(server.port(), "/api/v1/sessions", nlohmann::json::object()).status, 429);
  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) +
                          "/?PROLIFIC_PID=B02&STUDY_ID=STUDY&SESSION_ID=S2";
  const nlohmann::json r = drive(dir, {driver(), chromium, url, dir, "2"});
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - drained).count();
  ASSERT_FALSE(r.contains("error")) << r.dump();
  EXPECT_EQ(r["trials"], 2) << r.dump();
  // No token was back before 10 s after the draining, so the start waited.
  EXPECT_GE(waited_s, 9.5);
  std::cout << "the page started its session and answered 2 trials " << waited_s << " s after the bucket was emptied\n";
  auto d = plm::schema::SessionDb::open_read_only(dir + "/sessions/B02.sqlite");
  ASSERT_TRUE(d) << d.error().to_string();
  EXPECT_EQ(d->session()->participant, "B02");
  EXPECT_GE(d->attempts()->size(), 2u);
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

// Pixels of the wooden figure: wood is orange, background, floor and shadows are grey.
std::vector<bool> figure_mask(const plm_test::Image& im) {
  std::vector<bool> m(size_t(im.w) * size_t(im.h));
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) {
      const unsigned char* c = im.at(x, y);
      m[size_t(y) * size_t(im.w) + size_t(x)] = int(c[0]) - int(c[2]) > 24;
    }
  return m;
}

double iou(const std::vector<bool>& a, const std::vector<bool>& b) {
  size_t both = 0, either = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) both += a[i] && b[i], either += a[i] || b[i];
  return either ? double(both) / double(either) : 0;
}

// Mean absolute difference (0..255, over the channels) of the pixels in both masks.
double mean_difference_on(const plm_test::Image& a, const plm_test::Image& b, const std::vector<bool>& ma,
                          const std::vector<bool>& mb) {
  double sum = 0;
  size_t n = 0;
  for (int y = 0; y < a.h && y < b.h; ++y)
    for (int x = 0; x < a.w && x < b.w; ++x) {
      if (!ma[size_t(y) * size_t(a.w) + size_t(x)] || !mb[size_t(y) * size_t(b.w) + size_t(x)]) continue;
      for (int k = 0; k < 3; ++k) sum += std::abs(int(a.at(x, y)[k]) - int(b.at(x, y)[k])) / 3.0;
      ++n;
    }
  return n ? sum / double(n) : 255;
}

std::string lab_exe() { return bin_dir() + "/experiment/plm-experiment"; }

TEST(ServeBrowser, ThePageDrawsTheLabRenderersMannequin) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed; the page is not checked in a browser";
  const std::string dir = temp_dir("render");
  proc::Xvfb x;
  if (!x.start(dir, "1920x1080x24")) GTEST_SKIP() << "no Xvfb to run the lab renderer";
  // One trial in a 1280 x 720 window: the browser's window is as large.
  const std::string study = dir + "/study.json";
  write_file(study, "{\"trials\": 1, \"fixation_s\": 0.2, \"seed\": 7, \"window_width\": 1280, \"window_height\": 720}");
  const std::string observer = dir + "/observer.json";
  write_file(observer, R"({"truth": {"kind": "style"}, "rt_log_mean": -0.35, "rt_log_sd": 0.2, "timeout_rate": 0,
                           "lapse_rate": 0, "seed": 3})");
  const std::string lab_shots = dir + "/lab";
  fs::create_directories(lab_shots);
  const pid_t lab = proc::spawn(lab_exe(), {"--participant", "L", "--db", dir + "/lab.sqlite", "--config", study,
                                            "--simulate", observer, "--screenshots", lab_shots},
                                dir + "/lab.out", dir + "/lab.err", proc::on_display(x));
  ASSERT_EQ(proc::wait_exit(lab), 0) << read_file(dir + "/lab.err");
  auto d = plm::schema::SessionDb::open_read_only(dir + "/lab.sqlite");
  ASSERT_TRUE(d) << d.error().to_string();
  const auto rec = *d->attempts();
  ASSERT_FALSE(rec.empty());
  const auto& first = rec.front();  // the trial of the lab's first trial frame (trial.png)

  ServerProcess server(dir, {"--config", study, "--db", dir + "/sessions"});
  ASSERT_TRUE(server.start()) << server.stderr_text();
  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) + "/";
  const std::string shots = bin_dir() + "/tests/serve/browser-shots";
  fs::create_directories(shots);
  fs::copy_file(lab_shots + "/trial.png", shots + "/lab-trial.png", fs::copy_options::overwrite_existing);
  // The same trial; negative controls: a quarter of a gait cycle later, the walkers one place on.
  std::array<double, 4> later = first.phases;
  for (double& p : later) p = std::fmod(p + 0.25, 1.0);
  const auto& w = first.walkers;
  const nlohmann::json trials = nlohmann::json::array(
      {{{"walkers", w}, {"phases", first.phases}, {"shot", "page-trial.png"}},
       {{"walkers", w}, {"phases", later}, {"shot", "page-later-phase.png"}},
       {{"walkers", {w[1], w[2], w[3], w[0]}}, {"phases", first.phases}, {"shot", "page-other-walkers.png"}}});
  const nlohmann::json r = drive(dir, {driver(), chromium, url, shots, "0", "--render", trials.dump()});
  ASSERT_FALSE(r.contains("error")) << r.dump();
  auto image = [&](const std::string& name) {
    const plm_test::Image im = plm_test::load_png(shots + "/" + name);
    EXPECT_EQ(im.w, 1280) << name;  // the lab's window and the page's viewport
    EXPECT_EQ(im.h, 720) << name;
    return im;
  };
  const plm_test::Image lab_image = image("lab-trial.png"), page_image = image("page-trial.png");
  const auto lab_mask = figure_mask(lab_image), same = figure_mask(page_image),
             other_phase = figure_mask(image("page-later-phase.png")),
             other_walkers = figure_mask(image("page-other-walkers.png"));
  size_t figure = 0;
  for (bool b : lab_mask) figure += b;
  ASSERT_GT(figure, 4u * 2000u) << "the lab's screenshot shows no wooden figures";
  const double iou_same = iou(lab_mask, same), iou_phase = iou(lab_mask, other_phase),
               iou_walkers = iou(lab_mask, other_walkers);
  std::cout << "silhouette IoU with the lab renderer: same trial " << iou_same << ", phase + 0.25 " << iou_phase
            << ", other walkers " << iou_walkers << "\nscreenshots: " << shots << "/lab-trial.png " << shots
            << "/page-trial.png\n";
  EXPECT_GT(iou_same, 0.95);
  EXPECT_LT(iou_phase, 0.95);
  EXPECT_LT(iou_walkers, 0.95);
  // The same shading: the lab's shaders, light and colours (0.1 of 255 when measured).
  const double shade = mean_difference_on(lab_image, page_image, lab_mask, same);
  std::cout << "mean colour difference on the figures: " << shade << " of 255\n";
  EXPECT_LT(shade, 2.0);
  server.kill_now(SIGTERM);
  fs::remove_all(dir);
}

}  // namespace
