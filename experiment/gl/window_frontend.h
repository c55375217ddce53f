#pragma once
// The windowed front end of plm-experiment: a GLFW window with an OpenGL 3.3
// core context (vsync on), rendering on its own thread while the main thread
// waits on input events and timestamps each one as it arrives (docs/rendering.md).
#include <atomic>
#include <chrono>
#include <optional>
#include <functional>
#include <string>
#include <vector>

#include "experiment/responder.h"
#include "experiment/study_config.h"
#include "experiment/trial_scheduler.h"
#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm::experiment {

struct WindowOptions {
  bool fullscreen = false;
  int monitor = 0;  // fullscreen on this monitor (0 = primary)
  int width = 1280, height = 720;  // windowed size, screen coordinates
  // When set, the first frame of each kind of screen is saved there as
  // KIND.png (to_string(ScreenKind): form, instructions, practice_intro,
  // fixation, trial, break, end); the participant form also as
  // form-errors.png when it first shows validation errors.
  std::string screenshot_dir;
  // Session clock origin (times given to the scheduler are seconds since it,
  // std::chrono::steady_clock); default: when run_windowed_session starts.
  std::optional<std::chrono::steady_clock::time_point> clock_origin;
  // Timing probe (tests): called on the input thread with the session time
  // logged for each click (mouse or synthetic), right before it is handled.
  std::function<void(double t_s)> on_click_logged;
  // The connection to the X server was lost (the server died): called once,
  // after the scheduler was aborted ("display_lost"), to record the end; the
  // process then exits with the code it returns (Xlib cannot go on). Unset: exit 1.
  std::function<int()> on_display_lost;
  // The participant form (experiment/participant_form.h) before the
  // instructions, with the configuration's demographics fields, when a
  // person answers. on_form_done gets the completed answers
  // (session.demographics JSON) to store; an error there aborts the session.
  bool participant_form = false;
  std::function<Status(const std::string& demographics_json)> on_form_done;
};

struct DisplayInfo {
  std::string gl_vendor, gl_renderer;
  int width = 0, height = 0;  // framebuffer, pixels
  double refresh_hz = 0;      // measured: median of ~30 swap intervals
  bool vsync_effective = true;  // false: swaps did not wait for a refresh (frames are paced in software)
  std::string render_context;   // "own X connection" or "GLFW context" (render_context.h)
  // Measured at the start (experiment/gl/display_check.h): session.stimulus_size
  // (experiment/visual_angle.h) and the display rows of the pre-session check.
  std::string stimulus_size_json;
  std::vector<CheckRow> check;
};

// Runs a whole session in a real window (GLFW, OpenGL 3.3 core, vsync on),
// from scheduler.start() until the scheduler finishes (completed or aborted:
// quit from the pause overlay, window closed, stop_requested). Poses are
// sampled at the predicted display time of each frame. `responder` null: a
// person answers; otherwise it (a simulated observer, a replay) answers
// through synthetic clicks at the chosen quadrants' centres and the pause
// keys, through the same input path as the mouse and keyboard.
// `on_display_ready` is called once, from the render thread, after the
// refresh rate is measured and before scheduler.start(). Returns exit code 0
// (the session's status is the scheduler's); an error when no window or
// context can be created or the set lacks a planned walker.
Result<int> run_windowed_session(const WindowOptions&, const StimulusSet&, const StudyConfig&, TrialScheduler&,
                                 Responder* responder /* nullable: a person */,
                                 const std::function<void(const DisplayInfo&)>& on_display_ready,
                                 const std::atomic<bool>& stop_requested);

// Shows chosen walkers of a set in the grid with their ids, looping
// (max_frames 0 = until closed; Esc or Q closes). More than four ids: pages
// of four, Space / arrow keys turn the page. Empty ids: the first four.
Status run_preview(const WindowOptions&, const StimulusSet&, const StudyConfig&, const std::vector<std::string>& ids,
                   int max_frames);

// Renders the 2x2 grid (the set's first four walkers) for `frames` frames with
// vsync off and prints frame-time percentiles (p50, p90, p99, max, ms) to stdout.
Status run_frame_benchmark(const WindowOptions&, const StimulusSet&, const StudyConfig&, int frames);

// plm-experiment --check: opens the window as a session does (the grid sized
// as a session sizes it) and measures the display rows of the pre-session
// check (experiment/gl/display_check.h) with the configuration's thresholds.
// An error when no window can be opened.
Result<std::vector<CheckRow>> run_display_check(const WindowOptions&, const StimulusSet&, const StudyConfig&);

}  // namespace plm::experiment

namespace plm {
using experiment::DisplayInfo;
using experiment::run_display_check;
using experiment::run_frame_benchmark;
using experiment::run_preview;
using experiment::run_windowed_session;
using experiment::WindowOptions;
}  // namespace plm
