#pragma once
// The display part of the pre-session check (plm-experiment --check, and the
// same measurements at the start of every windowed session; the database part
// is experiment/system_check.h): the display and monitor, the refresh rate
// measured against the nominal one, whether vsync locks, render times and
// dropped frames while drawing the real grid, an input-latency self-test, and
// the stimulus size. docs/plm-experiment.md, "Checking the lab set-up".
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "experiment/gl/screen_painter.h"
#include "experiment/study_config.h"
#include "experiment/system_check.h"
#include "experiment/visual_angle.h"
#include "stimuli/stimulus_set.h"

struct GLFWwindow;

namespace plm::experiment {

// What GLFW says about the display, the monitor and the window (main thread).
struct DisplayFacts {
  std::string platform;          // e.g. "X11 display :99"
  int monitor_index = 0, monitor_count = 0;
  MonitorSize monitor;           // name, video mode, reported physical size
  double nominal_hz = 60;        // the video mode's refresh rate
  bool nominal_reported = true;  // false: the monitor reports none (60 Hz assumed)
  bool fullscreen = false;
  int window_w = 0, window_h = 0;  // screen coordinates
  int fb_w = 0, fb_h = 0;          // framebuffer pixels
  double fb_px_per_screen_px = 1;
};
// `nominal_hz`: the rate the window is paced at (the video mode's, 60 when it reports none).
DisplayFacts collect_display_facts(GLFWwindow* window, int monitor_index, bool fullscreen, double nominal_hz);

// Phase 1: buffer swaps of a cleared screen with vsync requested, for
// `duration_s` after a few warm-up swaps (stops early once they clearly do
// not wait for the refresh).
struct RefreshTiming {
  int intervals = 0;
  double span_s = 0;       // from the first to the last measured swap
  double median_s = 0;     // median swap interval
  double mean_hz = 0;      // intervals / span
  bool vsync_locked = true;  // the median is within 5 % of the nominal period (and not clearly below it)
  bool stable = true;        // at most a tenth of the intervals off the median by over 10 %
};
// `clear_and_swap` clears and swaps once (context current on this thread).
RefreshTiming measure_refresh_timing(const std::function<void()>& clear_and_swap, double duration_s,
                                     double nominal_hz);

// Phase 2: the real 2x2 grid (the set's first four walkers, animated) drawn
// for `duration_s`; each frame's render time (draw + glFinish) and the
// interval between swaps. Without vsync frames are paced in software at
// `period_s`, as a session paces them. `offscreen`: drawn into a framebuffer
// object and a cleared screen swapped instead (at a session's start, so the
// participant sees no walker before the instructions).
struct GridTiming {
  int frames = 0;
  double span_s = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;  // render time
  int dropped = 0;           // swap intervals longer than 1.5 periods
  double presented_hz = 0;   // frames / span
  bool offscreen = false;
};
GridTiming measure_grid_timing(const std::function<void()>& swap, ScreenPainter& painter, const StimulusSet& set,
                               int fb_w, int fb_h, double period_s, bool software_pacing, double duration_s,
                               bool offscreen);

// The input-latency self-test: synthetic pointer motions into the window
// (XTest, else XWarpPointer) from a connection of its own, each timed from
// just before it is sent to its arrival in the window's event callback. It
// measures the software path (X server, event delivery, the event loop), not
// the mouse hardware.
struct LatencyResult {
  bool available = false;
  std::string method;      // "XTest pointer motions" / "XWarpPointer pointer motions"
  std::string reason;      // why not available
  int sent = 0, arrived = 0;
  double median_ms = 0, max_ms = 0;
};
class InputLatencyProbe {
 public:
  // Starts the test on `window` (main thread; the main thread must then keep
  // handling events, e.g. glfwWaitEventsTimeout, until done()). Null, with
  // `why`, where it is not possible (not X11, no X connection).
  static std::unique_ptr<InputLatencyProbe> start(GLFWwindow* window, int samples, std::string* why);
  ~InputLatencyProbe();  // main thread: stops the test, restores the callback
  InputLatencyProbe(const InputLatencyProbe&) = delete;
  InputLatencyProbe& operator=(const InputLatencyProbe&) = delete;

  bool done() const { return done_; }
  // Waits (any thread) up to `timeout_s` for the end of the test.
  LatencyResult wait(double timeout_s);

 private:
  InputLatencyProbe() = default;
  static void on_cursor(GLFWwindow* w, double x, double y);
  void run();

  GLFWwindow* window_ = nullptr;
  void (*previous_)(GLFWwindow*, double, double) = nullptr;
  std::string display_name_;
  int win_x_ = 0, win_y_ = 0, win_w_ = 0, win_h_ = 0, samples_ = 0;
  std::mutex mutex_;
  std::condition_variable cv_;
  double expect_x_ = -1, expect_y_ = -1;
  bool arrived_ = false;
  std::chrono::steady_clock::time_point arrival_;
  std::atomic<bool> done_{false}, stop_{false};
  LatencyResult result_;
  std::thread thread_;
};

// The display rows of the check table (display, monitor, resolution,
// refresh_rate, vsync, frame_time, dropped_frames, input_latency, stimulus_size).
struct DisplayCheckInput {
  DisplayFacts facts;
  std::string gl_vendor, gl_renderer, gl_version;
  RefreshTiming refresh;
  GridTiming grid;
  LatencyResult latency;
  ScreenGeometry geometry;
  ViewingConfig viewing;
  double pixel_walker_height_px = 0;  // pixels-only layout: the standing mannequin as drawn
};
std::vector<CheckRow> display_check_rows(const DisplayCheckInput& in, const CheckConfig& c);

// The whole display check in one window whose GL context is current on this
// (the main) thread: both timing phases on screen, then the latency test.
std::vector<CheckRow> measure_display_check(GLFWwindow* window, ScreenPainter& painter, const StimulusSet& set,
                                            const StudyConfig& config, const DisplayFacts& facts);

}  // namespace plm::experiment
