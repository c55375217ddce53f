#pragma once
// The plm-experiment application: from parsed command-line options to a
// finished session database. main.cpp only parses arguments and calls this.
#include <atomic>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "experiment/observer.h"
#include "experiment/responder.h"
#include "experiment/study_config.h"
#include "experiment/trial_scheduler.h"
#include "schema/session_db.h"
#include "stimuli/stimulus_set.h"

namespace plm::experiment {

struct ExperimentOptions {
  std::string stimuli = "default21";  // set file or built-in name
  std::string participant;
  std::string db;
  std::string config_path;     // "" = defaults
  std::optional<long long> seed;
  std::string simulate_path;   // OBSERVER.json, "" = a person
  bool headless = false;
  bool realtime = false;       // headless: follow the wall clock
  double time_scale = 1.0;     // realtime: virtual seconds per wall second
  bool resume = false;
  bool force = false;
  std::string replay_path;     // SESSION.sqlite to re-run
  bool fullscreen = false;
  int monitor = 0;
  std::vector<std::string> preview;  // SET IDS... ; empty = no preview
  int benchmark_frames = 0;
  std::string write_config;    // FILE; "" = none
  std::string screenshot_dir;  // windowed: save first frames of each screen kind
  int preview_frames = 0;      // preview: stop after this many frames (0 = until closed)
  bool mix_responders = false; // --resume may continue with another responder (person / simulated / replay)
  bool check = false;          // --check: the pre-session check (experiment/system_check.h); exit 0 / 1
  std::string demographics_path;          // --demographics FILE.json: the session's demographic answers
  std::optional<int> participant_index;   // --participant-index K: the participant's place in a counterbalanced study
};

// The window front end, injected by main.cpp when the build has one (the
// library itself knows nothing of OpenGL). Mirrors experiment/gl/window_frontend.h.
struct WindowRequest {
  bool fullscreen = false;
  int monitor = 0;
  int width = 1280, height = 720;
  std::string screenshot_dir;
  double start_s = 0;  // session clock at the start (a resumed session continues its clock)
  // Called (on whichever thread saw it) when the connection to the X server is
  // lost, after the scheduler was aborted; records the end and returns the
  // exit code the process then exits with.
  std::function<int()> on_display_lost;
  // The participant form before the instructions (a person's session without
  // demographics yet); on_form_done stores its answers (session.demographics).
  bool participant_form = false;
  std::function<Status(const std::string& demographics_json)> on_form_done;
};
struct DisplayReport {
  std::string gl_vendor, gl_renderer;
  int width = 0, height = 0;
  double refresh_hz = 0;
  std::string stimulus_size_json;  // session.stimulus_size (experiment/visual_angle.h)
  std::vector<CheckRow> check;     // the display rows of the pre-session check, measured at the start
};
struct WindowHooks {
  std::function<Result<int>(const WindowRequest&, const StimulusSet&, const StudyConfig&, TrialScheduler&,
                            Responder*, const std::function<void(const DisplayReport&)>&,
                            const std::atomic<bool>&)>
      run_session;
  std::function<Status(const WindowRequest&, const StimulusSet&, const StudyConfig&, const std::vector<std::string>&,
                       int)>
      run_preview;
  std::function<Status(const WindowRequest&, const StimulusSet&, const StudyConfig&, int)> run_frame_benchmark;
  // --check: the display rows (experiment/gl/display_check.h).
  std::function<Result<std::vector<CheckRow>>(const WindowRequest&, const StimulusSet&, const StudyConfig&)>
      run_check;
};

// Exit codes: 0 completed (or a tool action done), 2 bad usage or input (one
// line on `err`), 3 the session ended aborted (quit, signal; everything
// saved, resumable), 1 an I/O failure during the session.
int run_experiment(const ExperimentOptions& o, const WindowHooks& window, std::ostream& out, std::ostream& err);

// Set by SIGINT/SIGTERM (install_signal_handlers); the session loop notices it
// and ends the session as aborted with everything saved.
std::atomic<bool>& stop_flag();
void install_signal_handlers();

// "" when two attempt lists hold the same trials (walkers, phases, outcome,
// choices, click times within `time_tolerance_s`, input method); otherwise the
// first difference.
std::string compare_attempts(const std::vector<schema::AttemptRecord>& recorded,
                             const std::vector<schema::AttemptRecord>& replayed, double time_tolerance_s = 1e-9);

// A replay in a window clicks on the real clock: its click times may trail the
// recording by the input thread's wake-up delay (20 ms allows a loaded machine).
constexpr double kWindowReplayToleranceS = 0.020;

}  // namespace plm::experiment
