// plm-experiment: runs a forced-choice session (window, or headless with a
// simulated observer), resumes, replays, previews stimuli. Logic in
// experiment/experiment_app.cpp; this file parses arguments.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "experiment/experiment_app.h"
#include "plm/version.h"
#include "stimuli/cli_conventions.h"
#include "stimuli/command_line.h"

#if PLM_HAVE_GL
#include "experiment/window_module.h"
#endif

namespace {

// The window front end is loaded when a window is asked for (experiment/window_module.h).
plm::experiment::WindowHooks window_hooks() {
#if PLM_HAVE_GL
  return plm::experiment::window_hooks_from_module({"plm-experiment-window.so", PLM_WINDOW_MODULE_INSTALLED});
#else
  return {};
#endif
}

// Seeds as plm-analyze reads them (stimuli/command_line.h): plain decimal
// digits, leading zeros allowed ("08" is 8, where CLI11 alone reads octal);
// no sign, no hex. Session seeds are SQLite integers, hence the upper bound.
CLI::Validator seed_number() { return plm::cli::whole_number(0, 9223372036854775807ULL).description(""); }

using plm::cli::usage_line;

}  // namespace

// Freed memory stays with the process for reuse instead of going back to the
// kernel: a session start frees a set file's text and JSON, then allocates
// the walkers' frames. Where a page's first touch is dear (about 10 us in
// some virtual machines) reused pages are most of a headless start-up.
static void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

static int run(int argc, char** argv) {
  keep_freed_memory();
  // First of all: a SIGTERM that arrives while the set loads must still end
  // the session as aborted, not kill the process with no database.
  plm::experiment::install_signal_handlers();
  plm::experiment::ExperimentOptions o;
  CLI::App app{"plm-experiment: run a forced-choice walking-perception session (docs/plm-experiment.md)"};
  app.set_version_flag("--version", std::string("plm-experiment ") + plm::kVersion);
  app.add_option("--stimuli", o.stimuli, "stimulus-set file or built-in set name")->capture_default_str();
  app.add_option("--participant", o.participant, "participant id, recorded in the session");
  app.add_option("--db", o.db, "session database file (SQLite) to create, or to resume");
  app.add_option("--config", o.config_path, "study configuration JSON (--write-config writes the defaults)")
      ->default_str("the paper's: 63 trials, 10 s limit, 1 s fixation");
  // Read as text and parsed in base 10: CLI11 would take "08" for octal.
  std::string seed_text;
  app.add_option("--seed", seed_text, "seed of the trial plan, a whole number (recorded)")
      ->transform(seed_number())
      ->default_str("the config's, else random");
  app.add_option("--simulate", o.simulate_path, "OBSERVER.json: a simulated participant answers");
  app.add_flag("--headless", o.headless, "no window: a virtual clock (needs --simulate or --replay)");
  app.add_flag("--realtime", o.realtime, "headless: follow the wall clock instead of running flat out");
  app.add_option("--time-scale", o.time_scale, "with --realtime: virtual seconds per wall-clock second")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_flag("--resume", o.resume, "continue the crashed or aborted session in --db where it stopped");
  app.add_flag("--force", o.force, "move an existing --db (or --write-config file) aside / replace it");
  app.add_option("--replay", o.replay_path, "re-run a recorded session on its own plan with its recorded answers");
  app.add_flag("--fullscreen", o.fullscreen, "full-screen window");
  app.add_option("--monitor", o.monitor, "monitor for --fullscreen (0 = primary)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--preview", o.preview, "SET [IDS...]: show walkers of a set in the grid, looping")->expected(1, -1);
  app.add_option("--preview-frames", o.preview_frames, "stop the preview after this many frames (0 = until closed)")
      ->capture_default_str();
  app.add_option("--benchmark-frames", o.benchmark_frames, "render N frames of the grid and print frame times")
      ->check(CLI::PositiveNumber);
  app.add_option("--screenshots", o.screenshot_dir, "save the first frame of each screen kind as PNG here");
  app.add_option("--write-config", o.write_config, "write the default study configuration to FILE and exit");
  app.add_flag("--check", o.check,
               "check the display, timing, input and the --db folder against the configuration's check "
               "thresholds, print the table and exit (0 all passed, 1 a check failed)");
  app.add_flag("--mix-responders", o.mix_responders,
               "with --resume: continue a session with another responder than recorded (a person's session "
               "with --simulate); plm-analyze leaves such sessions out unless --include-mixed");
  app.add_option("--demographics", o.demographics_path,
                 "FILE.json: the participant's demographic answers (field: value), checked against the study's "
                 "fields (a simulated session: else the observer file's demographics key)");
  int participant_index = 0;
  app.add_option("--participant-index", participant_index,
                 "K: the participant's place (0-based) in a counterbalanced study (else --participant is looked up "
                 "in the configuration's counterbalancing.participants)")
      ->transform(plm::cli::whole_number(0, 1000000).description(""));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "plm-experiment: " << usage_line(app, e, std::vector<std::string>(argv + 1, argv + argc))
              << " (see --help)\n";
    return 2;
  }
  if (app.count("--seed")) o.seed = std::stoll(seed_text);  // validated by seed_number()
  if (app.count("--participant-index")) o.participant_index = participant_index;
  return plm::experiment::run_experiment(o, window_hooks(), std::cout, std::cerr);
}

// Last resort: an exception that escaped the validation at the boundaries is a
// bug, but the user still gets one line and exit 1, never an abort.
int main(int argc, char** argv) {
  plm::cli::keep_freed_memory();
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", "plm-experiment", e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: internal error\n", "plm-experiment");
  }
  return 1;
}
