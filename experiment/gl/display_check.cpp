#include "experiment/gl/display_check.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

namespace plm::experiment {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(const char* f, ...) {
  char b[512];
  va_list a;
  va_start(a, f);
  std::vsnprintf(b, sizeof b, f, a);
  va_end(a);
  return b;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// q-quantile of sorted values (nearest rank below).
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  return sorted[std::min(sorted.size() - 1, size_t(q * double(sorted.size())))];
}

CheckRow make_row(const std::string& name, const std::string& measured, const std::string& threshold, bool ok,
                  std::optional<double> value = std::nullopt, const std::string& unit = "") {
  return CheckRow{name, measured, threshold, ok ? CheckResult::pass : CheckResult::fail, value, unit};
}

// A framebuffer object of the screen's size (colour + depth/stencil), for
// drawing the grid where nobody sees it.
struct OffscreenTarget {
  GLuint fbo = 0, colour = 0, depth = 0;
  bool ok = false;
  OffscreenTarget(int w, int h) {
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &colour);
    glBindRenderbuffer(GL_RENDERBUFFER, colour);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth);
    ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  ~OffscreenTarget() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(1, &colour);
    glDeleteRenderbuffers(1, &depth);
    glDeleteFramebuffers(1, &fbo);
  }
};

}  // namespace

RefreshTiming measure_refresh_timing(const std::function<void()>& clear_and_swap, double duration_s,
                                     double nominal_hz) {
  const double nominal_period = 1.0 / (nominal_hz > 0 ? nominal_hz : 60.0);
  for (int i = 0; i < 6; ++i) clear_and_swap();  // the first swaps include driver set-up
  std::vector<double> t{0.0};
  const auto t0 = Clock::now();
  std::vector<double> d;
  while (true) {
    clear_and_swap();
    t.push_back(seconds_since(t0));
    d.push_back(t.back() - t[t.size() - 2]);
    if (t.back() >= duration_s && d.size() >= 10) break;
    // Swaps that clearly do not wait for the refresh: no need to go on.
    if (d.size() >= 30 && median_of(d) < 0.5 * nominal_period) break;
    if (d.size() >= 200000) break;
  }
  RefreshTiming r;
  r.intervals = int(d.size());
  r.span_s = t.back() - t.front();
  r.median_s = median_of(d);
  r.mean_hz = r.span_s > 0 ? r.intervals / r.span_s : 0;
  // A vsync'd swap lands within a few % of the refresh period, never clearly
  // faster; slower (a multiple) means missed refreshes, not a missing vsync.
  r.vsync_locked = !(r.median_s < 1.5 * nominal_period && std::abs(r.median_s / nominal_period - 1.0) > 0.05);
  const auto off = std::count_if(d.begin(), d.end(), [&](double x) { return std::abs(x - r.median_s) > 0.1 * r.median_s; });
  r.stable = off * 10 <= long(d.size());
  return r;
}

GridTiming measure_grid_timing(const std::function<void()>& swap, ScreenPainter& painter, const StimulusSet& set,
                               int fb_w, int fb_h, double period_s, bool software_pacing, double duration_s,
                               bool offscreen) {
  GridTiming g;
  g.offscreen = offscreen;
  if (set.walkers.empty() || fb_w <= 0 || fb_h <= 0) return g;
  std::optional<OffscreenTarget> target;
  if (offscreen) target.emplace(fb_w, fb_h);
  GridFrame grid;
  for (size_t p = 0; p < 4; ++p) grid.walkers[p] = &set.walkers[p % set.walkers.size()];
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
  std::vector<double> render_ms, swaps;
  const auto t0 = Clock::now();
  Clock::time_point next{};
  for (int f = -3; ; ++f) {  // three warm-up frames
    const auto start = Clock::now();
    const double t = seconds_since(t0);
    for (size_t p = 0; p < 4; ++p) grid.loop_time_s[p] = t + 0.25 * double(p);
    if (target && target->ok) glBindFramebuffer(GL_FRAMEBUFFER, target->fbo);
    painter.draw_grid(grid, fb_w, fb_h);
    glFinish();
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (offscreen) {
      // The participant sees a cleared screen (drawn over in the back buffer
      // when no framebuffer object could be made).
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      painter.clear(fb_w, fb_h);
    }
    if (software_pacing) {
      const auto now = Clock::now();
      if (next == Clock::time_point{} || now - next > 4 * period) next = now;
      std::this_thread::sleep_until(next);
      next += period;
    }
    swap();
    if (f < 0) continue;
    render_ms.push_back(ms);
    swaps.push_back(seconds_since(t0));
    if (swaps.back() - swaps.front() >= duration_s && render_ms.size() >= 10) break;
  }
  g.frames = int(render_ms.size());
  g.span_s = swaps.back() - swaps.front();
  g.presented_hz = g.span_s > 0 ? (g.frames - 1) / g.span_s : 0;
  for (size_t i = 1; i < swaps.size(); ++i) g.dropped += swaps[i] - swaps[i - 1] > 1.5 * period_s;
  std::sort(render_ms.begin(), render_ms.end());
  g.p50_ms = quantile(render_ms, 0.5);
  g.p90_ms = quantile(render_ms, 0.9);
  g.p99_ms = quantile(render_ms, 0.99);
  g.max_ms = render_ms.back();
  return g;
}

std::vector<CheckRow> display_check_rows(const DisplayCheckInput& in, const CheckConfig& c) {
  std::vector<CheckRow> rows;
  const DisplayFacts& f = in.facts;
  rows.push_back(make_row("display", f.platform + "; OpenGL " + in.gl_version + ", " + in.gl_renderer,
                          "an OpenGL 3.3 core window", true));
  rows.push_back(make_row("monitor",
                          fmt("%d (%d connected): %s, %dx%d at %g Hz, reports %d x %d mm", f.monitor_index, f.monitor_count,
                              f.monitor.name.empty() ? "(no name)" : f.monitor.name.c_str(), f.monitor.width_px,
                              f.monitor.height_px, f.nominal_hz, f.monitor.width_mm, f.monitor.height_mm),
                          fmt("monitor %d exists (--monitor)", f.monitor_index), true));
  rows.push_back(make_row("resolution",
                          fmt("%dx%d (%s %dx%d, framebuffer %dx%d)", f.monitor.width_px, f.monitor.height_px,
                              f.fullscreen ? "full screen" : "window", f.window_w, f.window_h, f.fb_w, f.fb_h),
                          fmt(">= %dx%d (check.min_width, check.min_height)", c.min_width, c.min_height),
                          f.monitor.width_px >= c.min_width && f.monitor.height_px >= c.min_height,
                          f.monitor.width_px, "px"));

  const double nominal = f.nominal_hz > 0 ? f.nominal_hz : 60.0;
  const RefreshTiming& r = in.refresh;
  const GridTiming& g = in.grid;
  const double measured_hz = r.vsync_locked ? r.mean_hz : g.presented_hz;
  const std::string how =
      r.vsync_locked
          ? fmt("%.3f Hz: %d swap intervals over %.2f s (median %.3f ms)", r.mean_hz, r.intervals, r.span_s,
                r.median_s * 1000)
          : fmt("%.3f Hz paced in software (vsync not locked): %d frames over %.2f s", g.presented_hz, g.frames,
                g.span_s);
  rows.push_back(make_row("refresh_rate", how,
                          fmt("%g Hz nominal%s +- %g %% (check.refresh_tolerance)", nominal,
                              f.nominal_reported ? "" : " (assumed: none reported)", c.refresh_tolerance * 100),
                          std::abs(measured_hz / nominal - 1.0) <= c.refresh_tolerance, measured_hz, "Hz"));
  const std::string vs = r.vsync_locked
                             ? fmt("locked: median swap interval %.3f ms, nominal %.3f ms%s", r.median_s * 1000,
                                   1000 / nominal, r.stable ? "" : " (unstable)")
                             : fmt("not locked: swaps returned after %.3f ms (median), nominal period %.3f ms",
                                   r.median_s * 1000, 1000 / nominal);
  rows.push_back(make_row("vsync", vs,
                          c.require_vsync ? "locked (check.require_vsync)" : "not required (check.require_vsync false)",
                          r.vsync_locked || !c.require_vsync, r.median_s * 1000, "ms"));

  const double period_ms = r.vsync_locked ? r.median_s * 1000 : 1000 / nominal;
  const double max_ms = c.max_frame_time_ms ? *c.max_frame_time_ms : period_ms;
  rows.push_back(make_row(
      "frame_time",
      fmt("render time p50 %.2f, p90 %.2f, p99 %.2f, max %.2f ms (%d frames of the grid%s)", g.p50_ms, g.p90_ms,
          g.p99_ms, g.max_ms, g.frames, g.offscreen ? ", off screen" : ""),
      c.max_frame_time_ms ? fmt("p99 <= %g ms (check.max_frame_time_ms)", max_ms)
                          : fmt("p99 <= %.2f ms (one refresh period; check.max_frame_time_ms)", max_ms),
      g.frames > 0 && g.p99_ms <= max_ms, g.p99_ms, "ms"));
  rows.push_back(make_row("dropped_frames",
                          fmt("%d of %d frame intervals over 1.5 refresh periods", g.dropped, std::max(0, g.frames - 1)),
                          fmt("<= %d (check.max_dropped_frames)", c.max_dropped_frames),
                          g.frames > 0 && g.dropped <= c.max_dropped_frames, g.dropped, "frames"));

  const LatencyResult& L = in.latency;
  const std::string lat_threshold = fmt("median <= %g ms (check.max_input_latency_ms)", c.max_input_latency_ms);
  if (!L.available) {
    rows.push_back(CheckRow{"input_latency", "not available: " + L.reason, lat_threshold, CheckResult::not_available,
                            std::nullopt, ""});
  } else if (L.arrived == 0) {
    rows.push_back(make_row("input_latency",
                            fmt("none of %d %s arrived within 200 ms (is another window over this one?)", L.sent,
                                L.method.c_str()),
                            lat_threshold, false));
  } else {
    rows.push_back(make_row("input_latency",
                            fmt("median %.3f ms, max %.3f ms: %d of %d %s, sent to arrival in the event loop",
                                L.median_ms, L.max_ms, L.arrived, L.sent, L.method.c_str()),
                            lat_threshold, L.arrived == L.sent && L.median_ms <= c.max_input_latency_ms, L.median_ms,
                            "ms"));
  }

  if (!in.geometry.known) {
    rows.push_back(CheckRow{"stimulus_size",
                            fmt("pixels only (%s); standing walker %.1f px", in.geometry.unknown_reason.c_str(),
                                in.pixel_walker_height_px),
                            "the grid fits the window", CheckResult::not_available, in.pixel_walker_height_px, "px"});
  } else {
    const DegreeLayout D = degree_layout(in.viewing, in.geometry, f.fb_w, f.fb_h);
    rows.push_back(make_row(
        "stimulus_size",
        fmt("walker %g deg = %.1f px, spacing %g deg = %.1f px; %.2f px/deg at %g cm, screen %g cm wide (%s)",
            in.viewing.walker_height_deg, D.walker_height_px, in.viewing.grid_spacing_deg, D.spacing_px, D.px_per_deg,
            in.geometry.distance_cm, in.geometry.width_cm, in.geometry.width_source.c_str()),
        "the grid fits the window", D.fits, D.walker_height_px, "px"));
  }
  return rows;
}

std::vector<CheckRow> measure_display_check(GLFWwindow* window, ScreenPainter& painter, const StimulusSet& set,
                                            const StudyConfig& config, const DisplayFacts& facts) {
  DisplayCheckInput in;
  in.facts = facts;
  in.gl_vendor = reinterpret_cast<const char*>(glGetString(GL_VENDOR));
  in.gl_renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  in.gl_version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const int w = facts.fb_w, h = facts.fb_h;
  glfwSwapInterval(1);
  auto swap = [&] {
    glfwSwapBuffers(window);
    glfwPollEvents();
  };
  in.refresh = measure_refresh_timing([&] { painter.clear(w, h), swap(); }, config.check.duration_s, facts.nominal_hz);
  const double period = in.refresh.vsync_locked ? in.refresh.median_s : 1.0 / facts.nominal_hz;
  in.grid = measure_grid_timing(swap, painter, set, w, h, period, !in.refresh.vsync_locked, config.check.duration_s,
                                false);
  std::string why;
  if (auto probe = InputLatencyProbe::start(window, config.check.latency_samples, &why)) {
    const auto t0 = Clock::now();
    while (!probe->done() && seconds_since(t0) < 30) glfwWaitEventsTimeout(0.05);
    in.latency = probe->wait(1.0);
  } else {
    in.latency.reason = why;
  }
  in.geometry = painter.screen_geometry();
  in.viewing = config.viewing;
  in.pixel_walker_height_px = painter.walker_height_px(w, h);
  return display_check_rows(in, config.check);
}

LatencyResult InputLatencyProbe::wait(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return done_.load(); });
  if (!done_) {
    LatencyResult r;
    r.reason = "the self-test did not finish in time";
    return r;
  }
  return result_;
}

}  // namespace plm::experiment

// ---- X11 (after everything else: Xlib's macros, e.g. Status and None,
// would collide with the project's names) ----
#include <X11/Xlib.h>

extern "C" {
Display* glfwGetX11Display(void);
}

namespace plm::experiment {
namespace {

std::atomic<InputLatencyProbe*> g_probe{nullptr};

}  // namespace

DisplayFacts collect_display_facts(GLFWwindow* window, int monitor_index, bool fullscreen, double nominal_hz) {
  DisplayFacts f;
  const int platform = glfwGetX11Display() ? 1 : 0;
  const char* name = std::getenv("DISPLAY");
  f.platform = platform ? std::string("X11 display ") + (name ? name : "(default)") : std::string("not X11");
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  f.monitor_count = count;
  f.monitor_index = monitor_index;
  GLFWmonitor* m = monitor_index >= 0 && monitor_index < count ? monitors[monitor_index] : glfwGetPrimaryMonitor();
  if (m) {
    const char* n = glfwGetMonitorName(m);
    f.monitor.name = n ? n : "";
    if (const GLFWvidmode* mode = glfwGetVideoMode(m)) {
      f.monitor.width_px = mode->width, f.monitor.height_px = mode->height;
      f.nominal_reported = mode->refreshRate > 0;
    }
    glfwGetMonitorPhysicalSize(m, &f.monitor.width_mm, &f.monitor.height_mm);
  }
  f.nominal_hz = nominal_hz > 0 ? nominal_hz : 60.0;
  f.fullscreen = fullscreen;
  glfwGetWindowSize(window, &f.window_w, &f.window_h);
  glfwGetFramebufferSize(window, &f.fb_w, &f.fb_h);
  f.fb_px_per_screen_px = f.window_w > 0 ? double(f.fb_w) / f.window_w : 1.0;
  return f;
}

std::unique_ptr<InputLatencyProbe> InputLatencyProbe::start(GLFWwindow* window, int samples, std::string* why) {
  Display* shared = glfwGetX11Display();
  if (!shared) {
    if (why) *why = "the display is not an X11 one; no synthetic input to time";
    return nullptr;
  }
  std::unique_ptr<InputLatencyProbe> p(new InputLatencyProbe());
  p->window_ = window;
  p->display_name_ = DisplayString(shared);
  p->samples_ = std::max(1, samples);
  glfwGetWindowPos(window, &p->win_x_, &p->win_y_);
  glfwGetWindowSize(window, &p->win_w_, &p->win_h_);
  g_probe = p.get();
  p->previous_ = glfwSetCursorPosCallback(window, &InputLatencyProbe::on_cursor);
  p->thread_ = std::thread(&InputLatencyProbe::run, p.get());
  return p;
}

InputLatencyProbe::~InputLatencyProbe() {
  stop_ = true;
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (window_) glfwSetCursorPosCallback(window_, previous_);
  g_probe = nullptr;
}

void InputLatencyProbe::on_cursor(GLFWwindow* w, double x, double y) {
  const auto now = Clock::now();  // first: the arrival time
  InputLatencyProbe* p = g_probe.load();
  if (!p) return;
  {
    std::lock_guard<std::mutex> lock(p->mutex_);
    if (!p->arrived_ && std::abs(x - p->expect_x_) < 0.5 && std::abs(y - p->expect_y_) < 0.5) {
      p->arrived_ = true;
      p->arrival_ = now;
    }
  }
  p->cv_.notify_all();
  if (p->previous_) p->previous_(w, x, y);
}

void InputLatencyProbe::run() {
  LatencyResult r;
  auto finish = [&] {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      result_ = r;
      done_ = true;
    }
    cv_.notify_all();
    glfwPostEmptyEvent();  // wake the event loop that waits for us
  };
  Display* d = XOpenDisplay(display_name_.c_str());
  if (!d) {
    r.reason = "cannot open a second connection to the X server " + display_name_;
    return finish();
  }
  // XTest (libXtst, loaded at run time): input through the server's device
  // path. Without it, XWarpPointer (core protocol) moves the pointer too.
  using FakeMotion = int (*)(Display*, int, int, int, unsigned long);
  using QueryExt = int (*)(Display*, int*, int*, int*, int*);
  void* xtst = dlopen("libXtst.so.6", RTLD_NOW | RTLD_LOCAL);
  FakeMotion fake = xtst ? reinterpret_cast<FakeMotion>(dlsym(xtst, "XTestFakeMotionEvent")) : nullptr;
  QueryExt query = xtst ? reinterpret_cast<QueryExt>(dlsym(xtst, "XTestQueryExtension")) : nullptr;
  int a = 0, b = 0, c = 0, e = 0;
  const bool use_xtest = fake && query && query(d, &a, &b, &c, &e);
  r.available = true;
  r.method = use_xtest ? "XTest pointer motions" : "XWarpPointer pointer motions";
  const ::Window root = DefaultRootWindow(d);
  const int screen = DefaultScreen(d);
  ::Window root_return = 0, child = 0;
  int saved_x = 0, saved_y = 0, wx = 0, wy = 0;
  unsigned int mask = 0;
  const bool saved = XQueryPointer(d, root, &root_return, &child, &saved_x, &saved_y, &wx, &wy, &mask);
  auto move_to = [&](int x, int y) {
    if (use_xtest) fake(d, screen, x, y, 0);
    else XWarpPointer(d, 0, root, 0, 0, 0, 0, x, y);
    XFlush(d);
  };
  std::vector<double> ms;
  for (int i = -2; i < samples_ && !stop_; ++i) {  // two warm-up motions (entering the window)
    const int tx = std::clamp(win_w_ / 2 + ((i & 1) ? 9 : -9) + (i + 2) % 5, 0, std::max(0, win_w_ - 1));
    const int ty = std::clamp(win_h_ / 2 + ((i & 2) ? 5 : -5), 0, std::max(0, win_h_ - 1));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      expect_x_ = tx, expect_y_ = ty;
      arrived_ = false;
    }
    const auto sent = Clock::now();
    move_to(win_x_ + tx, win_y_ + ty);
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return arrived_ || stop_.load(); });
    if (i >= 0) {
      ++r.sent;
      if (arrived_) ++r.arrived, ms.push_back(std::chrono::duration<double, std::milli>(arrival_ - sent).count());
    }
    lock.unlock();
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  if (saved) move_to(saved_x, saved_y);  // the pointer goes back where it was
  XCloseDisplay(d);
  if (xtst) dlclose(xtst);
  if (!ms.empty()) {
    std::sort(ms.begin(), ms.end());
    r.median_ms = ms[ms.size() / 2];
    r.max_ms = ms.back();
  }
  finish();
}

}  // namespace plm::experiment
