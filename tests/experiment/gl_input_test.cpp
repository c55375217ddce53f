// Real X input into the real window: mouse clicks and keys are injected with
// the XTest extension (libXtst, loaded at run time) and go through GLFW like a
// person's. Checks that clicks are timestamped as they arrive, not once per
// frame (the error from injection to the logged time stays far below a frame),
// and that Esc opens the pause overlay and Q quits as aborted.
#include "experiment/gl/window_frontend.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <random>
#include <thread>

#include "experiment/session_log.h"
#include "experiment/trial_plan.h"
#include "stimuli/procedural_walker.h"

using namespace plm::experiment;
using Clock = std::chrono::steady_clock;

namespace {

// The few Xlib / XTest entry points used, resolved with dlsym so the test
// needs no X development headers.
struct XTest {
  void* x11 = nullptr;
  void* xtst = nullptr;
  void* display = nullptr;
  void* (*open_display)(const char*) = nullptr;
  int (*close_display)(void*) = nullptr;
  int (*flush)(void*) = nullptr;
  int (*sync)(void*, int) = nullptr;
  unsigned char (*keysym_to_keycode)(void*, unsigned long) = nullptr;
  int (*fake_button)(void*, unsigned, int, unsigned long) = nullptr;
  int (*fake_key)(void*, unsigned, int, unsigned long) = nullptr;
  int (*fake_motion)(void*, int, int, int, unsigned long) = nullptr;

  bool load() {
    x11 = dlopen("libX11.so.6", RTLD_NOW);
    xtst = dlopen("libXtst.so.6", RTLD_NOW);
    if (!x11 || !xtst) return false;
    open_display = reinterpret_cast<decltype(open_display)>(dlsym(x11, "XOpenDisplay"));
    close_display = reinterpret_cast<decltype(close_display)>(dlsym(x11, "XCloseDisplay"));
    flush = reinterpret_cast<decltype(flush)>(dlsym(x11, "XFlush"));
    sync = reinterpret_cast<decltype(sync)>(dlsym(x11, "XSync"));
    keysym_to_keycode = reinterpret_cast<decltype(keysym_to_keycode)>(dlsym(x11, "XKeysymToKeycode"));
    fake_button = reinterpret_cast<decltype(fake_button)>(dlsym(xtst, "XTestFakeButtonEvent"));
    fake_key = reinterpret_cast<decltype(fake_key)>(dlsym(xtst, "XTestFakeKeyEvent"));
    fake_motion = reinterpret_cast<decltype(fake_motion)>(dlsym(xtst, "XTestFakeMotionEvent"));
    if (!open_display || !flush || !sync || !fake_button || !fake_key || !fake_motion || !keysym_to_keycode) return false;
    display = open_display(nullptr);
    return display != nullptr;
  }
  void key(unsigned long keysym) {
    const unsigned code = keysym_to_keycode(display, keysym);
    fake_key(display, code, 1, 0);
    fake_key(display, code, 0, 0);
    flush(display);
  }
  ~XTest() {
    if (display) close_display(display);
  }
};

// Enough clicks for a p90; `--gtest_repeat` or a larger count for a p99.
const int kClicks = std::getenv("PLM_INPUT_CLICKS") ? std::atoi(std::getenv("PLM_INPUT_CLICKS")) : 40;

// The X server's own time of each button press, from XInput2 raw events on a
// connection of its own (libXi, loaded at run time; layouts are Xlib's ABI).
// Server time is milliseconds of the monotonic clock steady_clock also reads,
// truncated: logged − server time bounds the delivery + front-end delay from
// above, within about a millisecond.
struct RawPressClock {
  struct Cookie { int type; unsigned long serial; int send_event; void* display; int extension, evtype; unsigned cookie; void* data; };
  union Event { int type; Cookie xcookie; long pad[24]; };
  struct RawPrefix { int type; unsigned long serial; int send_event; void* display; int extension, evtype; unsigned long time; };
  struct Mask { int deviceid; int mask_len; unsigned char* mask; };
  static constexpr int kGenericEvent = 35, kRawButtonPress = 15, kAllMasterDevices = 1;

  void* display = nullptr;
  int opcode = 0;
  int (*next_event)(void*, Event*) = nullptr;
  int (*get_data)(void*, Cookie*) = nullptr;
  void (*free_data)(void*, Cookie*) = nullptr;
  int (*close_display)(void*) = nullptr;

  bool load(void* x11) {
    void* xi = dlopen("libXi.so.6", RTLD_NOW);
    if (!x11 || !xi) return false;
    auto open = reinterpret_cast<void* (*)(const char*)>(dlsym(x11, "XOpenDisplay"));
    auto query_ext = reinterpret_cast<int (*)(void*, const char*, int*, int*, int*)>(dlsym(x11, "XQueryExtension"));
    auto root = reinterpret_cast<unsigned long (*)(void*)>(dlsym(x11, "XDefaultRootWindow"));
    auto sync = reinterpret_cast<int (*)(void*, int)>(dlsym(x11, "XSync"));
    auto version = reinterpret_cast<int (*)(void*, int*, int*)>(dlsym(xi, "XIQueryVersion"));
    auto select = reinterpret_cast<int (*)(void*, unsigned long, Mask*, int)>(dlsym(xi, "XISelectEvents"));
    next_event = reinterpret_cast<decltype(next_event)>(dlsym(x11, "XNextEvent"));
    get_data = reinterpret_cast<decltype(get_data)>(dlsym(x11, "XGetEventData"));
    free_data = reinterpret_cast<decltype(free_data)>(dlsym(x11, "XFreeEventData"));
    close_display = reinterpret_cast<decltype(close_display)>(dlsym(x11, "XCloseDisplay"));
    if (!open || !query_ext || !root || !sync || !version || !select || !next_event || !get_data || !free_data) return false;
    display = open(nullptr);
    int ev = 0, err = 0, major = 2, minor = 0;
    if (!display || !query_ext(display, "XInputExtension", &opcode, &ev, &err) || version(display, &major, &minor) != 0)
      return false;
    unsigned char bits[4] = {0, 0, 0, 0};
    bits[kRawButtonPress >> 3] |= 1 << (kRawButtonPress & 7);
    Mask m{kAllMasterDevices, 4, bits};
    select(display, root(display), &m, 1);
    sync(display, 0);
    return true;
  }
  // Blocks until the next raw button press; its server time in seconds.
  double next_press_s() {
    for (;;) {
      Event e{};
      next_event(display, &e);
      if (e.type != kGenericEvent || e.xcookie.extension != opcode || !get_data(display, &e.xcookie)) continue;
      const bool press = e.xcookie.evtype == kRawButtonPress;
      const unsigned long ms = static_cast<const RawPrefix*>(e.xcookie.data)->time;
      free_data(display, &e.xcookie);
      if (press) return static_cast<double>(ms) / 1000.0;
    }
  }
  ~RawPressClock() {
    if (display) close_display(display);
  }
};

double seconds_since(Clock::time_point origin) {
  return std::chrono::duration<double>(Clock::now() - origin).count();
}

}  // namespace

TEST(GlInput, XTestClicksAreTimestampedOnArrivalAndEscThenQQuits) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY: run the gui tests under xvfb-run";
  XTest x;
  if (!x.load()) GTEST_SKIP() << "libX11/libXtst or the XTEST extension not available";

  StudyConfig config;
  config.trials = 3;
  config.time_limit_s = 30;  // the clicks below never end a trial
  config.fixation_s = 0.3;
  const plm::StimulusSet set = *plm::builtin_stimulus_set("default21");
  MemoryLog log;
  TrialScheduler scheduler(config, *make_study_plan(config, set.ids(), 2), log);

  // Fullscreen on monitor 0: the window covers the screen, so the pointer is on it.
  WindowOptions wo;
  wo.fullscreen = true;
  const Clock::time_point origin = Clock::now();
  wo.clock_origin = origin;
  std::mutex m;
  std::vector<double> logged;
  wo.on_click_logged = [&](double t) {
    std::lock_guard<std::mutex> lock(m);
    logged.push_back(t);
  };
  std::atomic<bool> ready{false}, stop{false};
  std::vector<double> injected, processed, generated;
  RawPressClock raw;
  const bool have_raw = raw.load(x.x11);
  // steady_clock counts from boot like the server's monotonic milliseconds.
  const double origin_mono_s = std::chrono::duration<double>(origin.time_since_epoch()).count();
  DisplayInfo info;
  std::thread injector([&] {
    while (!ready) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    // Top-left quadrant; the first click leaves the instructions, the rest
    // select and deselect the same walker, at random moments between frames.
    x.fake_motion(x.display, -1, info.width / 4, info.height / 4, 0);
    x.flush(x.display);
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> gap_ms(23, 61);
    for (int i = 0; i < kClicks; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms(rng)));
      injected.push_back(seconds_since(origin));
      x.fake_button(x.display, 1, 1, 0);
      // The server answers the sync after it has handled the fake press and
      // queued the event to the window's client: about when the event
      // reaches our process. Logged minus this is the front end's own delay.
      x.sync(x.display, 0);
      processed.push_back(seconds_since(origin));
      if (have_raw) generated.push_back(raw.next_press_s() - origin_mono_s);
      std::this_thread::sleep_for(std::chrono::milliseconds(8));
      x.fake_button(x.display, 1, 0, 0);
      x.flush(x.display);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    x.key(0xff1b);  // XK_Escape: pause overlay
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    x.key(0x71);  // XK_q: quit
    std::this_thread::sleep_for(std::chrono::seconds(5));
    stop = true;  // fallback, should the keys not arrive
  });
  auto rc = run_windowed_session(wo, set, config, scheduler, nullptr,
                                 [&](const DisplayInfo& d) { info = d, ready = true; }, stop);
  stop = true;
  injector.join();
  ASSERT_TRUE(rc.ok()) << rc.error().to_string();

  // Quit from the pause overlay (not the fallback signal) ended the session.
  EXPECT_EQ(scheduler.final_status(), plm::schema::SessionStatus::aborted);
  ASSERT_FALSE(log.attempts.empty());
  EXPECT_EQ(log.attempts.back().outcome, plm::schema::Outcome::aborted);
  bool quit_logged = false;
  for (const auto& e : log.events) quit_logged |= e.detail.find("quit") != std::string::npos;
  EXPECT_TRUE(quit_logged);

  // Each injected click was logged once, shortly after its injection.
  ASSERT_EQ(logged.size(), injected.size());
  auto percentiles = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    auto q = [&](double f) { return v[std::min(v.size() - 1, size_t(f * double(v.size())))]; };
    return std::array<double, 5>{q(0.5), q(0.9), q(0.99), v.back(), v.front()};
  };
  std::vector<double> total_ms, front_end_ms;
  for (size_t i = 0; i < logged.size(); ++i) {
    total_ms.push_back((logged[i] - injected[i]) * 1000);
    front_end_ms.push_back((logged[i] - processed[i]) * 1000);
  }
  const auto total = percentiles(total_ms), front_end = percentiles(front_end_ms);
  std::printf("input timestamp error, %zu clicks at %.1f Hz (ms: p50 / p90 / p99 / max)\n"
              "  injection -> logged (X server included): %.3f / %.3f / %.3f / %.3f\n"
              "  server handled -> logged (front end):    %.3f / %.3f / %.3f / %.3f\n",
              total_ms.size(), info.refresh_hz, total[0], total[1], total[2], total[3], front_end[0], front_end[1],
              front_end[2], front_end[3]);
  if (generated.size() == logged.size()) {
    std::vector<double> since_generated_ms;
    for (size_t i = 0; i < logged.size(); ++i) since_generated_ms.push_back((logged[i] - generated[i]) * 1000);
    const auto g = percentiles(since_generated_ms);
    std::printf("  server event time -> logged (ms clock):  %.3f / %.3f / %.3f / %.3f\n", g[0], g[1], g[2], g[3]);
    // Same clock or not: a click is never logged before the server made it,
    // nor (on an idle test machine) a frame after.
    EXPECT_GE(g[4], -0.001);
    EXPECT_LT(g[0], 1000.0 / info.refresh_hz);
  } else {
    std::printf("  (no XInput2 raw events: server event times not measured)\n");
  }
  EXPECT_GE(total[4], 0.0);  // no click is logged before it was made
  // Timestamping once per frame would give a median near half a frame
  // (8 ms at 60 Hz); arrival timestamps are well under that.
  EXPECT_LT(total[0], 0.3 * 1000 / info.refresh_hz);
}
