#include "experiment/gl/window_frontend.h"

#include "experiment/gl/render_context.h"
#include "experiment/gl/display_check.h"

#include <epoxy/gl.h>
// GLFW after epoxy: epoxy provides the GL declarations.
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <tuple>
#include <utility>

#include <unistd.h>

#include "experiment/gl/screen_painter.h"
#include "experiment/participant_form.h"
#include "stimuli/png.h"

namespace plm::experiment {

namespace {

using Clock = std::chrono::steady_clock;

std::string g_glfw_error;  // last GLFW error message (GLFW reports through a callback)

void on_glfw_error(int code, const char* message) {
  g_glfw_error = "GLFW error " + std::to_string(code) + ": " + (message ? message : "");
}

// glfwInit / glfwTerminate for one front-end call.
struct GlfwLibrary {
  bool ok = false;
  GlfwLibrary() {
    glfwSetErrorCallback(on_glfw_error);
    ok = glfwInit() == GLFW_TRUE;
  }
  ~GlfwLibrary() {
    if (ok) glfwTerminate();
  }
};

InputError display_error(const std::string& what) {
  return InputError{"display", "", what + (g_glfw_error.empty() ? "" : " (" + g_glfw_error + ")")};
}

// Opens the window with an OpenGL 3.3 core context; fullscreen on monitor
// `options.monitor` at its current video mode, or windowed.
Result<GLFWwindow*> open_window(const WindowOptions& options, const char* title, double* nominal_hz) {
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 0);  // no MSAA: fill rate matters on software renderers
  glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
  // No stencil: nothing uses it, and a depth buffer without one clears as a
  // plain fill rather than a masked read-modify-write.
  glfwWindowHint(GLFW_STENCIL_BITS, 0);
  GLFWmonitor* monitor = nullptr;
  int w = options.width, h = options.height;
  if (options.fullscreen) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    if (options.monitor < 0 || options.monitor >= count)
      return InputError{"--monitor", "", "monitor " + std::to_string(options.monitor) + " does not exist (" +
                                             std::to_string(count) + " connected)"};
    monitor = monitors[options.monitor];
  }
  const GLFWvidmode* mode = glfwGetVideoMode(monitor ? monitor : glfwGetPrimaryMonitor());
  *nominal_hz = mode && mode->refreshRate > 0 ? mode->refreshRate : 60.0;
  if (monitor && mode) {
    glfwWindowHint(GLFW_RED_BITS, mode->redBits);
    glfwWindowHint(GLFW_GREEN_BITS, mode->greenBits);
    glfwWindowHint(GLFW_BLUE_BITS, mode->blueBits);
    glfwWindowHint(GLFW_REFRESH_RATE, mode->refreshRate);
    w = mode->width, h = mode->height;
  }
  if (w <= 0 || h <= 0) return InputError{"--size", "", "window size must be positive"};
  GLFWwindow* win = glfwCreateWindow(w, h, title, monitor, nullptr);
  if (!win) return display_error("cannot create an OpenGL 3.3 core window");
  return win;
}

// Framebuffer pixels, bottom row first (glReadPixels) -> PNG written on a
// worker thread, so a screenshot does not stall the frame loop.
class ScreenshotWriter {
 public:
  void capture(const std::string& dir, const std::string& name, int w, int h) {
    std::vector<unsigned char> px(size_t(w) * size_t(h) * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, px.data());
    const std::string path = (std::filesystem::path(dir) / name).string();
    workers_.emplace_back([px = std::move(px), path, w, h]() {
      // PNG rows run top to bottom.
      std::vector<unsigned char> rows(px.size());
      const size_t stride = size_t(w) * 3;
      for (int y = 0; y < h; ++y) std::copy_n(&px[size_t(h - 1 - y) * stride], stride, &rows[size_t(y) * stride]);
      if (auto s = write_png_rgb(path, w, h, rows); !s) std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
    });
  }
  ~ScreenshotWriter() {
    for (auto& t : workers_) t.join();
  }

 private:
  std::vector<std::thread> workers_;
};

// Median and stability of the swap intervals measured at start.
struct RefreshMeasure {
  double period_s = 1.0 / 60;
  bool stable = true;
  bool vsync_effective = true;
};

// The first phase of the pre-session check (experiment/gl/display_check.h),
// which every session's start runs: swaps of a cleared screen for `duration_s`.
RefreshMeasure measure_refresh(RenderContext& context, ScreenPainter& painter, int fb_w, int fb_h,
                               double nominal_hz, double duration_s, RefreshTiming& timing) {
  timing = measure_refresh_timing([&] { painter.clear(fb_w, fb_h), context.swap(); }, duration_s, nominal_hz);
  RefreshMeasure m;
  // Not locked to the display's nominal rate: swaps do not wait for the
  // refresh (vsync ignored, e.g. a virtual X server); pace at the nominal rate.
  m.vsync_effective = timing.vsync_locked;
  m.period_s = timing.vsync_locked ? timing.median_s : 1.0 / nominal_hz;
  m.stable = !timing.vsync_locked || timing.stable;
  return m;
}

// Sleeps until the next tick of a software frame clock (when vsync is not in effect).
class FramePacer {
 public:
  explicit FramePacer(double period_s) : period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s))) {}
  void wait() {
    const auto now = Clock::now();
    if (next_ == Clock::time_point{} || now - next_ > 4 * period_) next_ = now;
    std::this_thread::sleep_until(next_);
    next_ += period_;
  }

 private:
  Clock::duration period_;
  Clock::time_point next_{};
};

// Everything the main (input) thread and the render thread share.
struct Session {
  const StimulusSet& set;
  const StudyConfig& config;
  TrialScheduler& scheduler;
  Responder* responder;  // null: a person answers
  const WindowOptions& options;
  GLFWwindow* window = nullptr;
  Clock::time_point origin;
  std::mutex mutex;  // guards scheduler
  std::atomic<bool> render_done{false}, exit_requested{false}, started{false}, stop_seen{false};
  std::atomic<int> fb_w{0}, fb_h{0};
  std::optional<InputError> render_error;  // written by the render thread before render_done
  double nominal_hz = 60;
  // The pre-session check at the start (experiment/gl/display_check.h): set
  // on the main thread before the render thread starts.
  DisplayFacts facts;
  ScreenGeometry geometry;
  std::unique_ptr<InputLatencyProbe> latency_probe;
  std::string latency_unavailable;
  // The participant form (WindowOptions::participant_form) and where the
  // render thread last drew its parts; both guarded by mutex.
  std::optional<ParticipantForm> form;
  FormLayout form_layout;
  // The last key press was not the form's (C that resumed from the pause):
  // the character GLFW reports for it right after must not be typed into the form.
  bool char_not_for_form = false;

  Session(const StimulusSet& s, const StudyConfig& c, TrialScheduler& t, Responder* r, const WindowOptions& w)
      : set(s), config(c), scheduler(t), responder(r), options(w) {}
  // Session clock: monotonic seconds since the session's origin.
  double now() const { return std::chrono::duration<double>(Clock::now() - origin).count(); }
};

// The session whose window is open, for the X I/O error handler.
std::atomic<Session*> g_live_session{nullptr};

// Xlib's I/O error handler (the X server is gone): ends the session as
// aborted with everything saved and exits; it must not return to Xlib. The
// second thread to lose its connection waits here for the first to exit.
[[noreturn]] void on_x_connection_lost() {
  static std::atomic<bool> seen{false};
  if (seen.exchange(true))
    for (;;) pause();
  std::fprintf(stderr, "plm-experiment: display: the connection to the X server was lost; ending the session\n");
  int code = 1;
  if (Session* S = g_live_session.load()) {
    const double t = S->now();
    // No thread holds the mutex across an X call, so this cannot deadlock.
    std::lock_guard<std::mutex> lock(S->mutex);
    if (!S->scheduler.finished()) S->scheduler.abort(t, "display_lost");
    if (S->options.on_display_lost) code = S->options.on_display_lost();
  }
  std::fflush(nullptr);
  _exit(code);
}

// Installs the handler for the life of one windowed session.
struct XConnectionWatch {
  explicit XConnectionWatch(Session& S) {
    g_live_session = &S;
    set_x_connection_lost_handler(on_x_connection_lost);
  }
  ~XConnectionWatch() {
    set_x_connection_lost_handler(nullptr);
    g_live_session = nullptr;
  }
};

using AttemptKey = std::tuple<bool, int, int>;  // practice, trial, attempt
constexpr double kReplayPauseS = 1.0;  // how long a replayed pause lasts (as headless)
AttemptKey key_of(const ScreenState& s) { return {s.practice, s.trial, s.attempt}; }

// After the form changed: once it is complete, its answers are stored and
// the instructions follow; a failure to store them aborts the session. Called
// with S.mutex held.
void after_form_input(Session& S, double t) {
  if (!S.form || !S.form->done() || S.scheduler.screen().kind != ScreenKind::form) return;
  Status stored = S.options.on_form_done ? S.options.on_form_done(S.form->stored_json()) : Status(Ok{});
  if (stored) S.scheduler.form_done(t);
  else S.scheduler.abort(t, "participant_form: " + stored.error().to_string());
}

// The form's keys (GLFW key codes; repeats too, so that a held Backspace
// deletes on). Called with S.mutex held.
void form_key(Session& S, int key, int mods, double t) {
  std::optional<FormKey> k;
  switch (key) {
    case GLFW_KEY_TAB: k = (mods & GLFW_MOD_SHIFT) ? FormKey::previous : FormKey::next; break;
    case GLFW_KEY_DOWN: k = FormKey::next; break;
    case GLFW_KEY_UP: k = FormKey::previous; break;
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER: k = FormKey::enter; break;
    case GLFW_KEY_BACKSPACE: k = FormKey::backspace; break;
    case GLFW_KEY_DELETE: k = FormKey::del; break;
    case GLFW_KEY_LEFT: k = FormKey::left; break;
    case GLFW_KEY_RIGHT: k = FormKey::right; break;
    case GLFW_KEY_HOME: k = FormKey::home; break;
    case GLFW_KEY_END: k = FormKey::end; break;
    case GLFW_KEY_SPACE: k = FormKey::space; break;
    default: break;
  }
  if (k && S.form && S.form->key(*k)) after_form_input(S, t);
}

// A typed character (GLFW's text input, after the keyboard layout).
void handle_char(Session& S, char32_t c, double t) {
  std::lock_guard<std::mutex> lock(S.mutex);
  if (std::exchange(S.char_not_for_form, false)) return;
  if (!S.started || S.scheduler.finished() || S.scheduler.screen().kind != ScreenKind::form || !S.form) return;
  if (S.form->type(c)) after_form_input(S, t);
}

// One click at window coordinates (x, y) taken at time t: the single input
// path for the mouse and for simulated observers.
void handle_click(Session& S, double x, double y, double t, InputMethod method) {
  int w = 0, h = 0;
  glfwGetWindowSize(S.window, &w, &h);
  std::lock_guard<std::mutex> lock(S.mutex);
  if (!S.started) return;
  if (S.scheduler.finished()) {
    S.exit_requested = true;
    return;
  }
  switch (S.scheduler.screen().kind) {
    case ScreenKind::instructions:
    case ScreenKind::practice_intro:
    case ScreenKind::break_screen: S.scheduler.proceed(t); break;
    case ScreenKind::form:
      // The form is laid out in framebuffer pixels; clicks come in window coordinates.
      if (S.form && w > 0 && h > 0 &&
          S.form->click(float(x * S.fb_w / w), float(y * S.fb_h / h), S.form_layout))
        after_form_input(S, t);
      break;
    case ScreenKind::trial: {
      const int p = quadrant_at(x, y, w, h);
      if (p >= 0) S.scheduler.select(p, t, method);
      break;
    }
    case ScreenKind::paused: S.scheduler.resume(t); break;
    case ScreenKind::end: S.exit_requested = true; break;
    case ScreenKind::fixation: break;
  }
}

// A key press (or, on the form, a key repeat).
void handle_key(Session& S, int key, double t, int mods = 0, bool repeat = false) {
  std::lock_guard<std::mutex> lock(S.mutex);
  if (!S.started) return;
  if (S.scheduler.finished()) {
    if (!repeat) S.exit_requested = true;
    return;
  }
  const ScreenKind kind = S.scheduler.screen().kind;
  S.char_not_for_form = kind != ScreenKind::form;
  if (kind == ScreenKind::form) {
    // Esc pauses as on every screen (C continues, Q quits); other keys fill the form.
    if (key == GLFW_KEY_ESCAPE) return repeat ? void() : S.scheduler.pause(t);
    return form_key(S, key, mods, t);
  }
  if (repeat) return;
  if (kind == ScreenKind::paused) {
    if (key == GLFW_KEY_C) S.scheduler.resume(t);
    if (key == GLFW_KEY_Q) S.scheduler.abort(t, "quit");
    return;
  }
  if (key == GLFW_KEY_ESCAPE) return S.scheduler.pause(t);
  if (kind == ScreenKind::instructions || kind == ScreenKind::practice_intro || kind == ScreenKind::break_screen)
    return S.scheduler.proceed(t);
  if (kind != ScreenKind::trial) return;
  int position = -1;
  if (key >= GLFW_KEY_1 && key <= GLFW_KEY_4) position = key - GLFW_KEY_1;
  if (key >= GLFW_KEY_KP_1 && key <= GLFW_KEY_KP_4) position = key - GLFW_KEY_KP_1;
  if (position >= 0) S.scheduler.select(position, t, InputMethod::keyboard);
}

// GLFW callbacks: each takes its timestamp first, as the event arrives.
Session* session_of(GLFWwindow* w) { return static_cast<Session*>(glfwGetWindowUserPointer(w)); }

void on_mouse_button(GLFWwindow* w, int button, int action, int) {
  Session& S = *session_of(w);
  const double t = S.now();
  if (button != GLFW_MOUSE_BUTTON_LEFT || action != GLFW_PRESS) return;
  double x = 0, y = 0;
  glfwGetCursorPos(w, &x, &y);
  if (S.options.on_click_logged) S.options.on_click_logged(t);
  handle_click(S, x, y, t, InputMethod::mouse);
}

void on_key(GLFWwindow* w, int key, int, int action, int mods) {
  Session& S = *session_of(w);
  const double t = S.now();
  if (action == GLFW_PRESS || action == GLFW_REPEAT) handle_key(S, key, t, mods, action == GLFW_REPEAT);
}

void on_char(GLFWwindow* w, unsigned codepoint) {
  Session& S = *session_of(w);
  handle_char(S, char32_t(codepoint), S.now());
}

void on_close(GLFWwindow* w) {
  Session& S = *session_of(w);
  const double t = S.now();
  std::lock_guard<std::mutex> lock(S.mutex);
  if (S.started && !S.scheduler.finished()) S.scheduler.abort(t, "window_closed");
  S.exit_requested = true;
}

void on_focus(GLFWwindow* w, int focused) {
  Session& S = *session_of(w);
  const double t = S.now();
  std::lock_guard<std::mutex> lock(S.mutex);
  if (S.started && !S.scheduler.finished()) S.scheduler.focus_changed(focused == GLFW_TRUE, t);
}

void on_framebuffer_size(GLFWwindow* w, int width, int height) {
  Session& S = *session_of(w);
  S.fb_w = width, S.fb_h = height;
}

// The main thread's part of the pre-session check at a session's start:
// what GLFW says of the monitor, the physical screen, and the input
// self-test, which runs while the render thread measures.
void prepare_check(Session& S) {
  S.facts = collect_display_facts(S.window, S.options.monitor, S.options.fullscreen, S.nominal_hz);
  S.geometry = resolve_screen_geometry(S.config.viewing, S.facts.monitor, S.facts.fb_px_per_screen_px);
  if (auto w = layout_warning(S.config.viewing, S.geometry, S.facts.fb_w, S.facts.fb_h); !w.empty())
    std::fprintf(stderr, "%s\n", w.c_str());
  S.latency_probe = InputLatencyProbe::start(S.window, S.config.check.latency_samples, &S.latency_unavailable);
}

// The rest of the pre-session check at a session's start (the refresh rate is
// measured already): the grid drawn off screen, the input self-test the main
// thread runs meanwhile, the stimulus size; into `info` for the database.
void measure_at_start(Session& S, RenderContext& context, ScreenPainter& painter, const RefreshTiming& refresh,
                      const RefreshMeasure& rm, DisplayInfo& info) {
  DisplayCheckInput in;
  in.facts = S.facts;
  in.facts.fb_w = S.fb_w, in.facts.fb_h = S.fb_h;
  in.gl_vendor = info.gl_vendor, in.gl_renderer = info.gl_renderer;
  in.gl_version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  in.refresh = refresh;
  in.grid = measure_grid_timing([&] { context.swap(); }, painter, S.set, S.fb_w, S.fb_h, rm.period_s,
                                !rm.vsync_effective, S.config.check.session_duration_s, true);
  if (S.latency_probe) in.latency = S.latency_probe->wait(5.0);
  else in.latency.reason = S.latency_unavailable;
  in.geometry = S.geometry;
  in.viewing = S.config.viewing;
  in.pixel_walker_height_px = painter.walker_height_px(S.fb_w, S.fb_h);
  info.check = display_check_rows(in, S.config.check);
  info.stimulus_size_json =
      stimulus_size_json(S.config.viewing, S.facts.monitor, S.geometry, S.fb_w, S.fb_h, in.pixel_walker_height_px)
          .dump();
}

// The render thread: owns the GL context, draws each frame for its predicted
// display time, swaps, and reports the swap to the scheduler at once.
void render_thread(Session& S, const std::function<void(const DisplayInfo&)>& on_display_ready) {
  std::unique_ptr<RenderContext> context = RenderContext::create(S.window);
  context->set_swap_interval(1);
  const bool shared_connection = context->shares_input_connection();
  {
    ScreenPainter painter;
    if (auto init = painter.init(S.config); !init) {
      S.render_error = init.error();
    } else {
      DisplayInfo info;
      info.gl_vendor = reinterpret_cast<const char*>(glGetString(GL_VENDOR));
      info.gl_renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
      info.width = S.fb_w, info.height = S.fb_h;
      painter.set_screen_geometry(S.geometry);
      RefreshTiming refresh;
      const RefreshMeasure rm = measure_refresh(*context, painter, S.fb_w, S.fb_h, S.nominal_hz,
                                                S.config.check.session_duration_s, refresh);
      info.refresh_hz = 1.0 / rm.period_s;
      info.vsync_effective = rm.vsync_effective;
      info.render_context = context->kind();
      if (!rm.vsync_effective)
        std::fprintf(stderr, "warning: buffer swaps do not wait for the display refresh (vsync not in effect); "
                             "pacing frames at %.1f Hz in software\n", info.refresh_hz);
      else if (!rm.stable)
        std::fprintf(stderr, "warning: the display refresh interval is unstable (median %.2f ms)\n",
                     rm.period_s * 1000);
      measure_at_start(S, *context, painter, refresh, rm, info);
      if (on_display_ready) on_display_ready(info);
      const double period = rm.period_s;
      FramePacer pacer(period);
      ScreenshotWriter shots;
      std::set<ScreenKind> shot;  // screen kinds saved as screenshots
      bool shot_form_errors = false;
      {
        std::lock_guard<std::mutex> lock(S.mutex);
        S.scheduler.start(S.now(), S.form.has_value());
        S.started = true;
      }
      glfwPostEmptyEvent();
      double last_swap = S.now();
      ScreenKind last_kind = ScreenKind::end;
      bool last_onset = false;
      AttemptKey anim_key{};
      bool anim_valid = false;
      double anim_origin = 0;
      double finished_at = -1;
      GridFrame grid;
      ScreenState s;
      std::optional<ParticipantForm> form;  // the form as this frame draws it
      while (!S.exit_requested) {
        bool finished = false;
        {
          std::lock_guard<std::mutex> lock(S.mutex);
          S.scheduler.update(S.now());
          finished = S.scheduler.finished();
          s = S.scheduler.screen();
          if (s.kind == ScreenKind::form && S.form) form = *S.form;
          if (finished && S.scheduler.final_status() != schema::SessionStatus::completed) break;
        }
        if (finished) {
          // The end screen stays until a key or click, or a few seconds.
          const double now = S.now();
          if (finished_at < 0) finished_at = now;
          if (now - finished_at > (S.responder ? 1.0 : S.config.end_screen_s)) break;
          s.kind = ScreenKind::end;
          s.text = S.config.texts.end;
        }
        const int w = S.fb_w, h = S.fb_h;
        // The frame becomes visible at the next refresh after the last swap.
        const double t_display = last_swap + period;
        if (s.kind == ScreenKind::trial) {
          if (!anim_valid || key_of(s) != anim_key) anim_key = key_of(s), anim_valid = true, anim_origin = t_display;
          if (!grid_for_trial(s, S.set, t_display - anim_origin, grid)) {
            S.render_error = InputError{"stimuli", "", "a planned walker is not in the stimulus set"};
            std::lock_guard<std::mutex> lock(S.mutex);
            S.scheduler.abort(S.now(), "missing_walker");
            break;
          }
          grid.banner = s.practice ? "Practice" : "";
          painter.draw_grid(grid, w, h);
        } else if (s.kind == ScreenKind::form && form) {
          FormLayout layout;
          painter.draw_form(*form, s.text, w, h, layout);
          {
            std::lock_guard<std::mutex> lock(S.mutex);
            S.form_layout = layout;
          }
          // The form as it first shows a problem, for the record (and the docs).
          if (!S.options.screenshot_dir.empty() && form->errors_visible() && !shot_form_errors) {
            shot_form_errors = true;
            shots.capture(S.options.screenshot_dir, "form-errors.png", w, h);
          }
        } else {
          painter.draw_text_screen(s.text, s.kind == ScreenKind::fixation, w, h);
        }
        if (!S.options.screenshot_dir.empty() && s.kind != ScreenKind::paused && !shot.count(s.kind)) {
          shot.insert(s.kind);
          shots.capture(S.options.screenshot_dir, std::string(to_string(s.kind)) + ".png", w, h);
        }
        // On a shared X connection the driver may have read an input event
        // into Xlib's queue while drawing (see below): wake the input thread
        // before waiting for the swap slot, not only after the swap.
        if (shared_connection) glfwPostEmptyEvent();
        if (!rm.vsync_effective) pacer.wait();
        context->swap();
        const double t = S.now();
        {
          std::lock_guard<std::mutex> lock(S.mutex);
          S.scheduler.frame_presented(t, period);
        }
        last_swap = t;
        // Wake the input thread when the screen changed (a simulated observer
        // schedules its clicks from the onset) and, on a shared X connection,
        // after every swap: the swap may have read an input event into Xlib's
        // queue, which the input thread, asleep on the socket, would not see
        // until more data arrived (up to a frame late).
        const bool onset = s.onset_s.has_value();
        if (shared_connection || s.kind != last_kind || onset != last_onset) glfwPostEmptyEvent();
        last_kind = s.kind, last_onset = onset;
      }
      glFinish();
      // However the loop ended (exit requested before the first frame, a
      // render error), a started session is never left running.
      std::lock_guard<std::mutex> lock(S.mutex);
      if (!S.scheduler.finished()) S.scheduler.abort(S.now(), S.stop_seen ? "signal" : "exit");
    }
  }  // painter's GL objects go while the context is current
  context->release();
  context.reset();
  S.render_done = true;
  glfwPostEmptyEvent();
}

// Synthetic input of a responder (simulated observer, replay), due at
// session times: a click, or a key of the pause overlay.
struct SyntheticInput {
  enum Action { click, pause, resume, abort } action = click;
  double due_s;
  int position;  // click: 0..3; -1 = window centre (instruction / end screens)
  AttemptKey key;
  ScreenKind kind;  // the screen it is meant for; dropped on any other
  InputMethod method = InputMethod::simulated;
};

// A responder's answer to one trial attempt as the input that makes it.
void plan_response(const Response& r, const ScreenState& s, double pause_s, std::vector<SyntheticInput>& out) {
  const double onset = *s.onset_s;
  using A = SyntheticInput;
  switch (r.kind) {
    case Response::answer:
      out.push_back({A::click, onset + r.first_click_s, r.first, key_of(s), ScreenKind::trial, r.method});
      out.push_back({A::click, onset + r.second_click_s, r.second, key_of(s), ScreenKind::trial, r.method});
      break;
    case Response::pause:
      out.push_back({A::pause, onset + r.first_click_s, -1, key_of(s), ScreenKind::trial});
      out.push_back({A::resume, onset + r.first_click_s + pause_s, -1, key_of(s), ScreenKind::paused});
      break;
    case Response::abort: out.push_back({A::abort, onset + r.first_click_s, -1, key_of(s), ScreenKind::trial}); break;
    case Response::timeout: break;
  }
}

}  // namespace

Result<int> run_windowed_session(const WindowOptions& options, const StimulusSet& set, const StudyConfig& config,
                                 TrialScheduler& scheduler, Responder* responder,
                                 const std::function<void(const DisplayInfo&)>& on_display_ready,
                                 const std::atomic<bool>& stop_requested) {
  GlfwLibrary glfw;
  if (!glfw.ok) return display_error("cannot initialise GLFW (is a display available?)");
  Session S(set, config, scheduler, responder, options);
  // The form is a person's: a responder (simulated, replay) brings its answers along.
  if (options.participant_form && !responder && !config.demographics.empty())
    S.form.emplace(config.demographics, config.texts.form_submit);
  XConnectionWatch watch(S);
  auto win = open_window(options, "plm-experiment", &S.nominal_hz);
  if (!win) return win.error();
  S.window = *win;
  glfwSetWindowUserPointer(S.window, &S);
  glfwSetMouseButtonCallback(S.window, on_mouse_button);
  glfwSetKeyCallback(S.window, on_key);
  glfwSetCharCallback(S.window, on_char);
  glfwSetWindowCloseCallback(S.window, on_close);
  glfwSetWindowFocusCallback(S.window, on_focus);
  glfwSetFramebufferSizeCallback(S.window, on_framebuffer_size);
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(S.window, &fw, &fh);
  S.fb_w = fw, S.fb_h = fh;
  S.origin = options.clock_origin ? *options.clock_origin : Clock::now();

  prepare_check(S);
  std::thread renderer(render_thread, std::ref(S), std::cref(on_display_ready));
  std::vector<SyntheticInput> pending;
  std::optional<AttemptKey> answered_key;
  ScreenKind planned_kind = ScreenKind::end;
  double planned_entered = -1;
  bool signalled = false;
  while (!S.render_done) {
    double timeout = 0.25;
    if (responder && S.started) {
      ScreenState s;
      {
        std::lock_guard<std::mutex> lock(S.mutex);
        s = S.scheduler.screen();
        if (S.scheduler.finished()) s.kind = ScreenKind::end;
      }
      // Plan the responder's input once per screen (per attempt on trials).
      if (s.kind == ScreenKind::trial && s.onset_s && answered_key != key_of(s)) {
        answered_key = key_of(s);
        plan_response(responder->respond(s, config.time_limit_s), s, kReplayPauseS, pending);
      } else if ((s.kind == ScreenKind::instructions || s.kind == ScreenKind::practice_intro ||
                  s.kind == ScreenKind::break_screen || s.kind == ScreenKind::end) &&
                 (planned_kind != s.kind || planned_entered != s.entered_s)) {
        // Reading the instructions / practice / break / end text takes the observer half a second.
        planned_kind = s.kind, planned_entered = s.entered_s;
        const double from = s.kind == ScreenKind::end ? S.now() : s.entered_s;
        pending.push_back({SyntheticInput::click, from + 0.5, -1, key_of(s), s.kind});
      }
      for (const auto& c : pending) timeout = std::min(timeout, c.due_s - S.now());
    }
    glfwWaitEventsTimeout(std::max(0.0, timeout));
    if (stop_requested && !signalled) {
      const double t = S.now();
      std::lock_guard<std::mutex> lock(S.mutex);
      // Before start() the render thread aborts on its way out (see there).
      S.stop_seen = true;
      if (S.started) {
        signalled = true;
        if (!S.scheduler.finished()) S.scheduler.abort(t, "signal");
      }
      S.exit_requested = true;
    }
    // Fire the synthetic input that is due, through the mouse's and keys' paths.
    for (size_t i = 0; i < pending.size();) {
      if (pending[i].due_s > S.now()) {
        ++i;
        continue;
      }
      const SyntheticInput c = pending[i];
      pending.erase(pending.begin() + long(i));
      ScreenState s;
      {
        std::lock_guard<std::mutex> lock(S.mutex);
        s = S.scheduler.screen();
        if (S.scheduler.finished()) s.kind = ScreenKind::end;
      }
      // Input planned for an attempt that already ended (time limit) is dropped.
      if (s.kind != c.kind || (c.kind == ScreenKind::trial && key_of(s) != c.key)) continue;
      if (c.action != SyntheticInput::click) {
        const double t = S.now();
        if (c.action == SyntheticInput::pause) handle_key(S, GLFW_KEY_ESCAPE, t);
        if (c.action == SyntheticInput::resume) handle_key(S, GLFW_KEY_C, t);
        if (c.action == SyntheticInput::abort) {
          std::lock_guard<std::mutex> lock(S.mutex);
          S.scheduler.abort(t, "replay: the recorded session ended here");
          S.exit_requested = true;
        }
        continue;
      }
      int w = 0, h = 0;
      glfwGetWindowSize(S.window, &w, &h);
      const auto xy = c.position >= 0 ? quadrant_centre(c.position, w, h) : std::array<double, 2>{w / 2.0, h / 2.0};
      const double t = S.now();
      if (options.on_click_logged) options.on_click_logged(t);
      handle_click(S, xy[0], xy[1], t, c.method);
    }
  }
  renderer.join();
  S.latency_probe.reset();  // restores the cursor callback (main thread)
  glfwDestroyWindow(S.window);
  if (S.render_error) return *S.render_error;
  return 0;
}

namespace {

// A window and painter for the preview and the benchmark (single thread).
struct SimpleWindow {
  GLFWwindow* window = nullptr;
  int fb_w = 0, fb_h = 0;
  double nominal_hz = 60;
  ~SimpleWindow() {
    if (window) glfwDestroyWindow(window);
  }
};

Status open_simple(const WindowOptions& options, const char* title, SimpleWindow& sw) {
  auto win = open_window(options, title, &sw.nominal_hz);
  if (!win) return win.error();
  sw.window = *win;
  glfwMakeContextCurrent(sw.window);
  glfwGetFramebufferSize(sw.window, &sw.fb_w, &sw.fb_h);
  return Ok{};
}

// The physical screen of a simple window (sizes in degrees when it is known).
ScreenGeometry screen_geometry_of(const SimpleWindow& sw, const WindowOptions& options, const StudyConfig& config,
                                  bool warn) {
  const DisplayFacts f = collect_display_facts(sw.window, options.monitor, options.fullscreen, sw.nominal_hz);
  const ScreenGeometry g = resolve_screen_geometry(config.viewing, f.monitor, f.fb_px_per_screen_px);
  if (auto w = layout_warning(config.viewing, g, f.fb_w, f.fb_h); !w.empty() && warn)
    std::fprintf(stderr, "%s\n", w.c_str());
  return g;
}

void on_preview_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  int* page_step = static_cast<int*>(glfwGetWindowUserPointer(w));
  if (key == GLFW_KEY_ESCAPE || key == GLFW_KEY_Q) glfwSetWindowShouldClose(w, GLFW_TRUE);
  if (key == GLFW_KEY_SPACE || key == GLFW_KEY_RIGHT || key == GLFW_KEY_PAGE_DOWN) *page_step += 1;
  if (key == GLFW_KEY_LEFT || key == GLFW_KEY_PAGE_UP) *page_step -= 1;
}

}  // namespace

Status run_preview(const WindowOptions& options, const StimulusSet& set, const StudyConfig& config,
                   const std::vector<std::string>& ids_in, int max_frames) {
  std::vector<const Walker*> walkers;
  std::vector<std::string> ids = ids_in;
  if (ids.empty())
    for (size_t i = 0; i < std::min<size_t>(4, set.walkers.size()); ++i) ids.push_back(set.walkers[i].id);
  for (const auto& id : ids) {
    const Walker* w = set.find(id);
    if (!w) return InputError{set.name, "walker " + id, "no such walker in the set"};
    walkers.push_back(w);
  }
  if (walkers.empty()) return InputError{set.name, "", "the set has no walkers"};
  GlfwLibrary glfw;
  if (!glfw.ok) return display_error("cannot initialise GLFW (is a display available?)");
  SimpleWindow sw;
  if (auto s = open_simple(options, "plm-experiment preview", sw); !s) return s;
  int page_step = 0;
  glfwSetWindowUserPointer(sw.window, &page_step);
  glfwSetKeyCallback(sw.window, on_preview_key);
  glfwSwapInterval(1);
  Status result = Ok{};
  {
    ScreenPainter painter;
    if (auto s = painter.init(config); !s) {
      result = s;
    } else {
      painter.set_screen_geometry(screen_geometry_of(sw, options, config, true));
      const int pages = int((walkers.size() + 3) / 4);
      ScreenshotWriter shots;
      const auto start = Clock::now();
      auto last = start;
      for (int frame = 0; max_frames == 0 || frame < max_frames; ++frame) {
        glfwPollEvents();
        if (glfwWindowShouldClose(sw.window)) break;
        glfwGetFramebufferSize(sw.window, &sw.fb_w, &sw.fb_h);
        const int page = ((page_step % pages) + pages) % pages;
        const double t = std::chrono::duration<double>(Clock::now() - start).count();
        GridFrame grid;
        for (size_t p = 0; p < 4; ++p) {
          const size_t k = size_t(page) * 4 + p;
          if (k >= walkers.size()) continue;
          grid.walkers[p] = walkers[k];
          grid.loop_time_s[p] = t;
          grid.labels[p] = walkers[k]->id + (walkers[k]->label.empty() ? "" : "  (" + walkers[k]->label + ")");
        }
        if (pages > 1) grid.banner = "page " + std::to_string(page + 1) + " of " + std::to_string(pages);
        painter.draw_grid(grid, sw.fb_w, sw.fb_h);
        if (frame == 0 && !options.screenshot_dir.empty()) shots.capture(options.screenshot_dir, "preview.png", sw.fb_w, sw.fb_h);
        glfwSwapBuffers(sw.window);
        // Without vsync (virtual displays) do not spin: hold the nominal rate.
        const auto period = std::chrono::duration<double>(1.0 / sw.nominal_hz);
        const auto now = Clock::now();
        if (now - last < period) std::this_thread::sleep_for(period - (now - last));
        last = Clock::now();
      }
    }
  }
  glfwMakeContextCurrent(nullptr);
  return result;
}

namespace {
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
}  // namespace

Status run_frame_benchmark(const WindowOptions& options, const StimulusSet& set, const StudyConfig& config,
                           int frames) {
  if (frames <= 0) return InputError{"--benchmark-frames", "", "must be a positive number of frames"};
  if (set.walkers.empty()) return InputError{set.name, "", "the set has no walkers"};
  GlfwLibrary glfw;
  if (!glfw.ok) return display_error("cannot initialise GLFW (is a display available?)");
  SimpleWindow sw;
  if (auto s = open_simple(options, "plm-experiment benchmark", sw); !s) return s;
  glfwSwapInterval(0);  // measure the renderer, not the display
  Status result = Ok{};
  {
    ScreenPainter painter;
    if (auto s = painter.init(config); !s) {
      result = s;
    } else {
      painter.set_screen_geometry(screen_geometry_of(sw, options, config, false));
      GridFrame grid;
      for (size_t p = 0; p < 4; ++p) {
        grid.walkers[p] = &set.walkers[p % set.walkers.size()];
        grid.selected[p] = p == 1;  // one selection frame, as during a trial
      }
      const int warmup = 10;
      std::vector<double> ms;
      ms.reserve(size_t(frames));
      auto last = Clock::now();
      double cpu0 = 0;
      for (int f = -warmup; f < frames; ++f) {
        if (f == 0) cpu0 = process_cpu_s();
        glfwPollEvents();
        for (size_t p = 0; p < 4; ++p) grid.loop_time_s[p] = f / 60.0 + 0.25 * double(p);
        painter.draw_grid(grid, sw.fb_w, sw.fb_h);
        glfwSwapBuffers(sw.window);
        // Wait for the frame to be finished so each interval holds all its work.
        glFinish();
        const auto now = Clock::now();
        if (f >= 0) ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
        last = now;
      }
      const double cpu_ms = (process_cpu_s() - cpu0) * 1000 / frames;
      std::sort(ms.begin(), ms.end());
      auto pct = [&](double q) { return ms[std::min(ms.size() - 1, size_t(q * double(ms.size())))]; };
      std::printf("frames %d at %dx%d (%s)\n", frames, sw.fb_w, sw.fb_h,
                  reinterpret_cast<const char*>(glGetString(GL_RENDERER)));
      std::printf("frame time ms: p50 %.2f  p90 %.2f  p99 %.2f  max %.2f\n", pct(0.50), pct(0.90), pct(0.99),
                  ms.back());
      // CPU time of all threads (the software rasteriser's too): what a frame
      // costs independently of how busy the machine is.
      std::printf("cpu time per frame, all threads of this process: %.2f ms\n", cpu_ms);
      std::fflush(stdout);
    }
  }
  glfwMakeContextCurrent(nullptr);
  return result;
}

Result<std::vector<CheckRow>> run_display_check(const WindowOptions& options, const StimulusSet& set,
                                                const StudyConfig& config) {
  if (set.walkers.empty()) return InputError{set.name, "", "the set has no walkers"};
  GlfwLibrary glfw;
  if (!glfw.ok) return display_error("cannot initialise GLFW (is a display available?)");
  SimpleWindow sw;
  if (auto s = open_simple(options, "plm-experiment check", sw); !s) return s.error();
  std::vector<CheckRow> rows;
  Status result = Ok{};
  {
    ScreenPainter painter;
    if (auto s = painter.init(config); !s) {
      result = s;
    } else {
      painter.set_screen_geometry(screen_geometry_of(sw, options, config, false));
      const DisplayFacts facts = collect_display_facts(sw.window, options.monitor, options.fullscreen, sw.nominal_hz);
      rows = measure_display_check(sw.window, painter, set, config, facts);
    }
  }
  glfwMakeContextCurrent(nullptr);
  if (!result) return result.error();
  return rows;
}

}  // namespace plm::experiment
