// plm-analyze: session databases -> difference matrix, analysis, figures, report.
//   plm-analyze SESSIONS... --out DIR [--include-incomplete] [--exclude P]... [--seed N]
//   plm-analyze export SESSIONS... --csv FILE | --out DIR
//   plm-analyze merge SESSIONS... --out all.sqlite
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "analysis/balance.h"
#include "analysis/inclusion.h"
#include "analysis/report_writer.h"
#include "analysis/session_export.h"
#include "analysis/session_loader.h"
#include "analysis/session_merge.h"
#include "analysis/study_analysis.h"
#include "analysis/trial_export.h"
#include "plm/version.h"
#include "schema/pg_connection.h"
#include "stimuli/cli_conventions.h"

namespace pa = plm::analysis;

namespace {

int fail(const plm::InputError& e) {
  std::cerr << e.to_string() << "\n";
  return 2;
}

void warn(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::cerr << "plm-analyze: warning: " << w << "\n";
}

const std::string kVersionLine = std::string("plm-analyze ") + plm::kVersion;
const std::vector<std::string> kCommands = {"export", "merge"};

using plm::cli::whole_number;

// CLI::Range lets "nan" and "inf" through; this wants a finite number with
// lo < x <= hi (or lo <= x <= hi when `lo_included`).
CLI::Validator finite_number(double lo, double hi, bool lo_included, const std::string& what) {
  return CLI::Validator(
      [=](std::string& in) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(in.c_str(), &end);
        const bool number = !in.empty() && *end == '\0' && std::isfinite(v);
        if (!number || !(lo_included ? v >= lo : v > lo) || v > hi) return "'" + in + "' is not " + what;
        return "";
      },
      what);
}

// A first word that is no option, names no file or folder and does not look
// like a path is a mistyped command, not a missing session: the line for it.
std::optional<std::string> unknown_command(const std::string& word) {
  std::error_code ec;
  if (word.empty() || word[0] == '-' || word.find_first_of("/.") != std::string::npos ||
      std::filesystem::exists(word, ec))
    return std::nullopt;
  const std::string best = plm::cli::closest_name(word, kCommands);
  std::string line = "plm-analyze: unknown command '" + word + "'";
  if (!best.empty()) return line + " (did you mean '" + best + "'?)";
  return line + " and no such session file or folder (commands: export, merge; see --help)";
}

// Parses with CLI11; usage errors become one line and exit code 2.
bool parse(CLI::App& app, int argc, char** argv, int& code) {
  try {
    app.parse(argc, argv);
    return true;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      code = app.exit(e);
    } else {
      std::cerr << "plm-analyze: " << e.what() << " (see --help)\n";
      code = 2;
    }
    return false;
  }
}

// The command line as provenance records it: a database URL's password masked.
struct MaskedArgs {
  std::vector<std::string> text;
  std::vector<char*> argv;
  MaskedArgs(int argc, char** in) {
    for (int i = 0; i < argc; ++i) text.push_back(plm::schema::is_postgresql_url(in[i]) ? plm::schema::mask_password(in[i]) : in[i]);
    for (auto& t : text) argv.push_back(t.data());
    argv.push_back(nullptr);
  }
};

int export_files(const std::vector<std::string>& inputs, const std::string& dir) {
  auto r = pa::export_session_files(inputs, dir);
  if (!r) return fail(r.error());
  warn(r->warnings);
  std::printf("wrote %d session file%s into %s\n", r->sessions, r->sessions == 1 ? "" : "s", dir.c_str());
  return 0;
}

int run_export(int argc, char** argv) {
  CLI::App app{"plm-analyze export: the tidy trial table, one row per attempt (timeouts included), or lab-format "
               "session files, one per session (e.g. of a PostgreSQL database)"};
  app.set_version_flag("--version", kVersionLine);
  std::vector<std::string> inputs;
  std::string csv, dir;
  app.add_option("sessions", inputs, "session databases, folders of them, or postgresql:// URLs")->required();
  auto* csv_opt = app.add_option("--csv", csv, "output CSV file");
  auto* out_opt = app.add_option("--out", dir, "folder for one session file per session (<participant>.sqlite)");
  csv_opt->excludes(out_opt);
  int code = 0;
  if (!parse(app, argc, argv, code)) return code;
  if (csv.empty() && dir.empty()) {
    std::cerr << "plm-analyze: export needs --csv FILE (the trial table) or --out DIR (session files) (see --help)\n";
    return 2;
  }
  if (!dir.empty()) return export_files(inputs, dir);
  auto study = pa::load_study(inputs);
  if (!study) return fail(study.error());
  warn(study->warnings);
  if (auto s = pa::write_tidy_trials(csv, *study); !s) return fail(s.error());
  size_t rows = 0;
  for (const auto& s : study->sessions) rows += s.attempts.size();
  std::printf("wrote %s: %zu attempts of %zu sessions\n", csv.c_str(), rows, study->sessions.size());
  return 0;
}

int run_merge(int argc, char** argv) {
  CLI::App app{"plm-analyze merge: one database holding every distinct session"};
  app.set_version_flag("--version", kVersionLine);
  std::vector<std::string> inputs;
  std::string out;
  app.add_option("sessions", inputs, "session databases, folders of them, or postgresql:// URLs")->required();
  app.add_option("--out", out, "the merged database to create (must not exist)")->required();
  int code = 0;
  if (!parse(app, argc, argv, code)) return code;
  auto r = pa::merge_sessions(inputs, out);
  if (!r) return fail(r.error());
  warn(r->warnings);
  std::printf("wrote %s: %d sessions from %d files\n", out.c_str(), r->sessions, r->files);
  return 0;
}

int run_analyze(int argc, char** argv) {
  CLI::App app{
      "plm-analyze: aggregate session databases into the perceptual difference matrix, analyse it "
      "(triangle inequality, PCA, k-means, reliability, MDS) and write matrix.json, CSVs, figures and report.html.\n"
      "Subcommands: 'plm-analyze export SESSIONS... --csv FILE', 'plm-analyze merge SESSIONS... --out all.sqlite'."};
  app.set_version_flag("--version", kVersionLine);
  std::vector<std::string> inputs;
  std::string out;
  pa::InclusionOptions inc;
  pa::AnalysisOptions opt;
  double max_rt = -1, max_timeouts = -1;
  app.add_option("sessions", inputs, "session databases (*.sqlite), folders of them, or postgresql:// URLs");
  app.add_option("--out", out, "output folder")->required();
  app.add_flag("--include-incomplete", inc.include_incomplete, "also count answered trials of aborted/crashed sessions");
  app.add_flag("--include-simulated", inc.include_simulated,
               "also count sessions answered by a simulated observer (pilots, CI, scripts/demo)");
  app.add_flag("--include-mixed", inc.include_mixed,
               "also count sessions answered by more than one responder (a person's session resumed with --simulate)");
  app.add_option("--exclude", inc.exclude, "leave out a participant (repeatable)")->allow_extra_args(false);
  app.add_option("--max-median-rt", max_rt, "exclude participants whose median response time exceeds S seconds")
      ->check(finite_number(0, 1e9, false, "a number of seconds above 0"))
      ->default_str("off");
  app.add_option("--max-timeout-share", max_timeouts, "exclude participants whose share of timed-out attempts exceeds F")
      ->check(finite_number(0, 1, true, "a share from 0 to 1"))
      ->default_str("off");
  app.add_option("--seed", opt.seed, "seed for k-means, split-half, bootstrap and the triangle null")
      ->capture_default_str()
      ->transform(whole_number(0, UINT64_MAX).description(""));
  app.add_option("--restarts", opt.kmeans_restarts, "k-means restarts (>= 20)")->capture_default_str()->transform(whole_number(20, 100000));
  app.add_option("--split-half", opt.split_half_repeats, "split-half repeats")->capture_default_str()->transform(whole_number(1, 1000000));
  app.add_option("--bootstrap", opt.bootstrap_repeats, "bootstrap repeats")->capture_default_str()->transform(whole_number(1, 1000000));
  app.add_option("--triangle-null", opt.triangle_null_permutations,
                 "random-answer permutations for the triangle-inequality null")
      ->capture_default_str()
      ->transform(whole_number(1, 1000000));
  int code = 0;
  if (!parse(app, argc, argv, code)) return code;
  if (app.count("--max-median-rt")) inc.max_median_rt_s = max_rt;
  if (app.count("--max-timeout-share")) inc.max_timeout_share = max_timeouts;
  if (inputs.empty()) return fail({"", "", "plm-analyze: no session databases given (see --help)"});

  auto study = pa::load_study(inputs);
  if (!study) return fail(study.error());
  warn(study->warnings);
  auto sel = pa::select_trials(*study, inc);
  if (!sel) return fail(sel.error());
  std::vector<std::string> labels;
  for (const auto& w : study->walkers) labels.push_back(w.label);
  const pa::StudyAnalysis a = pa::analyse(static_cast<int>(study->walkers.size()),
                                          static_cast<int>(sel->participants.size()), sel->choices, labels, opt);
  const MaskedArgs shown(argc, argv);
  const plm::plot::Provenance prov = pa::study_provenance(*study, opt, argc, shown.argv.data());
  const pa::AnalysedStudy s{*study, *sel, a, inc, opt, &prov};
  if (auto w = pa::write_outputs(out, s); !w) return fail(w.error());
  std::printf("%zu sessions, %zu participants, %zu trials, %zu walkers (%zu sessions excluded)\n", sel->sessions.size(),
              sel->participants.size(), sel->choices.size(), study->walkers.size(), sel->exclusions.size());
  std::printf("pairs shown: min %d, median %.1f, max %d; %d never shown\n", a.coverage.min_shown, a.coverage.median_shown,
              a.coverage.max_shown, a.coverage.missing);
  std::printf("triangle inequality: %lld of %lld (%.2f %%)", a.triangle.satisfied, a.triangle.total,
              100.0 * a.triangle.fraction);
  if (const pa::TriangleNull& t = a.triangle_null; t.permutations)
    std::printf("; random answers on the same trials: %.2f %% [%.2f, %.2f], p = %.3f", 100.0 * t.fraction, 100.0 * t.lo,
                100.0 * t.hi, t.p);
  std::printf("\n");
  if (a.split_half.available)
    std::printf("split-half r = %.3f, Spearman-Brown %.3f\n", a.split_half.r, a.split_half.spearman_brown);
  if (a.agreement.available) {
    std::printf("k-means vs labels: %d of %d agree; against their label:", a.agreement.agreeing, a.agreement.labelled);
    for (int i : a.agreement.misplaced) std::printf(" %s", study->walkers[i].id.c_str());
    std::printf("%s\n", a.agreement.misplaced.empty() ? " none" : "");
  }
  std::printf("balance: %s\n", pa::balance_sentence(pa::study_balance(*study, *sel)).c_str());
  std::printf("wrote %s/{matrix.json,difference.csv,shown.csv,chosen.csv,summary.json,report.html,*.svg,*.pdf,*.png}\n", out.c_str());
  return 0;
}

int run(int argc, char** argv) {
  const std::string first = argc > 1 ? argv[1] : "";
  // Subcommands by their first word; everything else is the analysis.
  if (first == "export") return run_export(argc - 1, argv + 1);
  if (first == "merge") return run_merge(argc - 1, argv + 1);
  if (auto line = unknown_command(first)) {
    std::cerr << *line << "\n";
    return 2;
  }
  return run_analyze(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  // Bad input is reported where it is read (exit 2); anything that escapes is
  // a bug: still one line and exit 1, never an abort.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "plm-analyze: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "plm-analyze: internal error\n";
  }
  return 1;
}
