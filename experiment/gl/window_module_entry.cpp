// The window module's entry (experiment/window_module.h): the hooks that run
// sessions, previews, the frame benchmark and the display check in a GLFW
// window. Built into plm-experiment-window.so; plm-experiment loads it when a
// window is asked for.
#include <chrono>

#include "experiment/gl/window_frontend.h"
#include "experiment/window_module.h"

namespace {

using namespace plm::experiment;

WindowOptions options(const WindowRequest& r) {
  WindowOptions w;
  w.fullscreen = r.fullscreen;
  w.monitor = r.monitor;
  w.width = r.width;
  w.height = r.height;
  w.screenshot_dir = r.screenshot_dir;
  // Session time start_s is now: a resumed session's clock continues.
  w.clock_origin = std::chrono::steady_clock::now() -
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(r.start_s));
  w.on_display_lost = r.on_display_lost;
  w.participant_form = r.participant_form;
  w.on_form_done = r.on_form_done;
  return w;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) void plm_experiment_window_hooks(WindowHooks* h) {
  static_assert(std::is_same_v<decltype(&plm_experiment_window_hooks), WindowModuleEntry>);
  h->run_session = [](const WindowRequest& r, const plm::StimulusSet& set, const StudyConfig& c, TrialScheduler& s,
                      Responder* o, const std::function<void(const DisplayReport&)>& ready,
                      const std::atomic<bool>& stop) {
    return run_windowed_session(options(r), set, c, s, o, [&](const DisplayInfo& d) {
      ready(DisplayReport{d.gl_vendor, d.gl_renderer, d.width, d.height, d.refresh_hz, d.stimulus_size_json, d.check});
    }, stop);
  };
  h->run_preview = [](const WindowRequest& r, const plm::StimulusSet& set, const StudyConfig& c,
                      const std::vector<std::string>& ids, int frames) {
    return run_preview(options(r), set, c, ids, frames);
  };
  h->run_frame_benchmark = [](const WindowRequest& r, const plm::StimulusSet& set, const StudyConfig& c,
                              int frames) { return run_frame_benchmark(options(r), set, c, frames); };
  h->run_check = [](const WindowRequest& r, const plm::StimulusSet& set, const StudyConfig& c) {
    return run_display_check(options(r), set, c);
  };
}
