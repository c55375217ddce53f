// plm-fit: fits the perceptual metric toolkit to a difference matrix and
// prints the paper's table; `compare` and `maps` use fitted metrics and sets.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "metric/features.h"
#include "metric/fit_table.h"
#include "metric/motion_maps.h"
#include "stimuli/parallel.h"
#include "metric/report.h"
#include "metric/table_output.h"
#include "plm/version.h"
#include "plot/provenance.h"
#include "stimuli/bake.h"
#include "stimuli/cli_conventions.h"
#include "stimuli/stimulus_set.h"
#include "stimuli/procedural_walker.h"

namespace {

int fail(const plm::InputError& e) {
  std::fprintf(stderr, "%s\n", e.to_string().c_str());
  return 2;
}

const plm::Walker* find_walker(const plm::StimulusSet& set, const std::string& id, const std::string& set_path,
                               plm::InputError& err) {
  const plm::Walker* w = set.find(id);
  if (!w) err = {set_path, "", "no walker '" + id + "' in the stimulus set"};
  return w;
}

bool is_bvh_path(const std::string& s) {
  const std::string ext = std::filesystem::path(s).extension().string();
  return ext == ".bvh" || ext == ".BVH";
}

// A walker of the set, or a BVH file baked on the fly onto the mannequin
// (kept in `storage` so the pointer stays valid).
const plm::Walker* resolve_walker(const plm::StimulusSet& set, const std::string& id_or_bvh,
                                  const std::string& set_path, plm::Walker& storage, plm::InputError& err) {
  if (!is_bvh_path(id_or_bvh)) return find_walker(set, id_or_bvh, set_path, err);
  auto baked = plm::bake_bvh_file(id_or_bvh);
  if (!baked) {
    err = baked.error();
    return nullptr;
  }
  storage = std::move(*baked);
  return &storage;
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app{"plm-fit: fit the perceptual motion metric to a difference matrix (the paper's table)"};
  app.set_version_flag("--version", std::string("plm-fit ") + plm::kVersion);
  std::string stimuli = "default21", matrix, trials, out, method = "exact", model, cells;
  int starts = 1000, choice_starts = 100, samples = 100, bootstrap = 200, threads = plm::default_threads();
  double lapse = -1.0;
  unsigned long long seed = 1;
  bool no_cv = false;
  app.add_option("--stimuli", stimuli, "stimulus set file or built-in name")->capture_default_str();
  app.add_option("--matrix", matrix, "matrix.json from plm-analyze (the paper's difference method)");
  app.add_option("--trials", trials, "tidy trial CSV from plm-analyze export (the choice method)");
  app.add_option("--model", model,
                 "choice, difference or both (default: choice with --trials, difference with --matrix only); "
                 "difference without --matrix uses D from the trials")
      ->check(CLI::IsMember({"choice", "difference", "both"}));
  app.add_option("--lapse", lapse, "choice method: hold the lapse rate at this value (default: fitted in [0, 0.5])")
      ->check(CLI::Range(0.0, 0.99));
  app.add_option("--cells", cells, "comma-separated cells to fit (e.g. angles-manhattan,all-sigmoid; default all)");
  app.add_option("--out", out, "output directory");
  app.add_option("--starts", starts, "random starts per fit of the difference method")
      ->capture_default_str()
      ->transform(plm::cli::whole_number(1, 1000000));
  app.add_option("--choice-starts", choice_starts,
                 "random starts per fit of the choice method (the table's 'starts at best' column "
                 "says how many reached the optimum)")
      ->capture_default_str()
      ->transform(plm::cli::whole_number(1, 1000000));
  app.add_option("--seed", seed, "random seed, a whole number (recorded in the outputs)")
      ->capture_default_str()
      ->transform(plm::cli::whole_number(0, UINT64_MAX).description(""));
  app.add_option("--method", method, "exact (alternating NNLS) or gd (projected gradient descent)")
      ->check(CLI::IsMember({"exact", "gd"}))
      ->capture_default_str();
  app.add_option("--samples", samples, "samples per gait cycle N")->capture_default_str()->transform(plm::cli::whole_number(4, 1000));
  app.add_option("--bootstrap", bootstrap, "bootstrap resamples per cell")->capture_default_str()->transform(plm::cli::whole_number(0, 100000));
  app.add_option("--threads", threads, "worker threads (default: the machine's cores)")->capture_default_str()->transform(plm::cli::whole_number(1, 256));
  app.add_flag("--no-cv", no_cv, "skip cross-validation (leave-one-walker-out, or participant-out)");
  std::string bootstrap_cells = "all";
  app.add_option("--bootstrap-cells", bootstrap_cells,
                 "bootstrap every cell (all, the default: every table marks weights not identified) or only the best")
      ->check(CLI::IsMember({"all", "best"}))
      ->capture_default_str();

  auto* compare = app.add_subcommand("compare", "distance of two walkers under a metric file");
  std::string metric_path, a_id, b_id;
  compare->add_option("--metric", metric_path, "metric JSON file")->required();
  compare->add_option("A", a_id, "first walker id, or a BVH file baked on the fly")->required();
  compare->add_option("B", b_id, "second walker id, or a BVH file baked on the fly")->required();
  compare->add_option("--stimuli", stimuli, "stimulus set file or built-in name");

  auto* maps = app.add_subcommand("maps", "motion maps per component and group (SVG, PDF, PNG)");
  std::string maps_out;
  maps->add_option("A", a_id, "first walker id")->required();
  maps->add_option("B", b_id, "second walker id")->required();
  maps->add_option("--stimuli", stimuli, "stimulus set file or built-in name");
  maps->add_option("--out", maps_out, "output directory")->required();
  maps->add_option("--samples", samples, "samples per gait cycle N")->capture_default_str()->transform(plm::cli::whole_number(4, 1000));
  std::string maps_scale = "shared";
  maps->add_option("--scale", maps_scale,
                   "colour scale: shared (every group map of a component on one scale) or own (each map 0 to its maximum)")
      ->check(CLI::IsMember({"shared", "own"}))
      ->capture_default_str();
  app.require_subcommand(0, 1);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string line = plm::cli::usage_line(app, e, std::vector<std::string>(argv + 1, argv + argc));
    std::fprintf(stderr, "plm-fit: %s (see --help)\n", line.c_str());
    return 2;
  }

  auto set = plm::open_stimulus_set(stimuli);
  if (!set) return fail(set.error());
  plm::InputError err;

  if (*compare) {
    auto metric = plm::Metric::load(metric_path);
    if (!metric) return fail(metric.error());
    plm::Walker baked_a, baked_b;
    const plm::Walker* a = resolve_walker(*set, a_id, stimuli, baked_a, err);
    const plm::Walker* b = a ? resolve_walker(*set, b_id, stimuli, baked_b, err) : nullptr;
    if (!a || !b) return fail(err);
    const std::string bad = metric->skeleton_mismatch(a->loop.skeleton);
    if (!bad.empty()) return fail({metric_path, "key skeleton", bad});
    int phase = 0;
    const double d = metric->clip_distance(metric->prepare(*a), metric->prepare(*b), &phase);
    std::printf("%s %s %.6f (best phase %d of %d samples; calibrated to D: %.4f)\n", a->id.c_str(), b->id.c_str(), d,
                phase, metric->samples(), metric->calibrated(d));
    return 0;
  }

  if (*maps) {
    const plm::Walker* a = find_walker(*set, a_id, stimuli, err);
    const plm::Walker* b = a ? find_walker(*set, b_id, stimuli, err) : nullptr;
    if (!a || !b) return fail(err);
    std::error_code ec;
    std::filesystem::create_directories(maps_out, ec);
    if (ec) return fail({maps_out, "", "cannot create directory: " + ec.message()});
    const plm::WalkerFeatures fa = plm::compute_features(*a, samples), fb = plm::compute_features(*b, samples);
    const plm::WeightGroups groups = plm::mannequin_weight_groups();
    const plm::MapScales scales = maps_scale == "shared" ? plm::map_maxima(fa, fb, groups, true) : plm::MapScales{};
    auto files = plm::write_motion_maps(fa, fb, groups, maps_out, a->id, b->id, scales);
    if (!files) return fail(files.error());
    std::printf("wrote %zu motion maps to %s\n", files->size(), maps_out.c_str());
    return 0;
  }

  if ((matrix.empty() && trials.empty()) || out.empty()) {
    std::fprintf(stderr, "plm-fit: --out and --matrix or --trials are required (see --help)\n");
    return 2;
  }
  if (model.empty()) model = trials.empty() ? "difference" : "choice";
  if (model != "difference" && trials.empty()) {
    std::fprintf(stderr, "plm-fit: --model %s needs --trials (the tidy CSV of plm-analyze export)\n", model.c_str());
    return 2;
  }
  plm::TableOptions opt;
  opt.fit.starts = starts;
  opt.fit.seed = seed;
  opt.fit.threads = threads;
  opt.fit.method = method == "gd" ? plm::FitMethod::gd : plm::FitMethod::exact;
  opt.choice.starts = choice_starts;
  opt.choice.seed = seed;
  opt.choice.threads = threads;
  opt.choice.lapse = lapse;
  opt.samples = samples;
  opt.bootstrap = bootstrap;
  opt.bootstrap_all = bootstrap_cells == "all";
  opt.cross_validate = !no_cv;
  for (size_t a = 0; a < cells.size();) {
    const size_t b = std::min(cells.find(',', a), cells.size());
    if (b > a) opt.cells.push_back(cells.substr(a, b - a));
    a = b + 1;
  }
  std::string unknown;
  if (!opt.cells.empty() && plm::select_cells(opt.cells, &unknown).empty()) {
    std::fprintf(stderr, "plm-fit: --cells: no cell '%s' (cells are <angles|positions|velocities|all>-"
                 "<squared|manhattan|sigmoid|sigmoid-s|power>)\n", unknown.c_str());
    return 2;
  }
  // A progress bar only where someone watches it: stderr on a terminal.
  if (isatty(STDERR_FILENO))
    opt.progress = [](double f) {
      const int w = 40, k = static_cast<int>(f * w);
      std::fprintf(stderr, "\r[%s%s] %3d%%", std::string(k, '#').c_str(), std::string(w - k, ' ').c_str(),
                   static_cast<int>(f * 100));
      if (f >= 1.0) std::fprintf(stderr, "\r%*s\r", w + 8, "");
      std::fflush(stderr);
    };
  std::vector<plm::FitTable> tables;
  std::optional<plm::ChoiceTrials> loaded;
  if (!trials.empty()) {
    auto t = plm::load_choice_trials(trials);
    if (!t) return fail(t.error());
    auto r = plm::reindex_walkers(*t, set->ids(), trials);
    if (!r) return fail(r.error());
    loaded = std::move(*r);
  }
  if (model == "difference" || model == "both") {
    if (!matrix.empty()) {
      auto m = plm::load_perceptual_matrix(matrix);
      if (!m) return fail(m.error());
      auto table = plm::fit_paper_table(*set, *m, matrix, opt);
      if (!table) return fail(table.error());
      tables.push_back(std::move(*table));
    } else {
      auto table = plm::fit_trials_table(*set, *loaded, trials, plm::FitModel::difference, opt);
      if (!table) return fail(table.error());
      tables.push_back(std::move(*table));
    }
  }
  if (model == "choice" || model == "both") {
    auto table = plm::fit_trials_table(*set, *loaded, trials, plm::FitModel::choice, opt);
    if (!table) return fail(table.error());
    tables.push_back(std::move(*table));
  }
  std::vector<const plm::FitTable*> ptrs;
  for (const plm::FitTable& table : tables) {
    std::printf("%s", plm::table_text(table).c_str());
    std::printf("left out %d missing pairs; fitted %zu pairs\n", table.missing_pairs, table.pairs.size());
    const auto& t = table.time;
    std::printf("time: features %.2fs, precompute %.2fs, outer tables %.2fs, align %.2fs, nnls %.2fs, cv %.2fs, "
                "bootstrap %.2fs, total %.2fs\n\n",
                t.features, t.precompute, t.outer_tables, t.align, t.nnls, t.cv, t.bootstrap, t.total);
    ptrs.push_back(&table);
  }
  std::vector<plm::WalkerFeatures> features;
  for (const std::string& id : tables[0].walkers) features.push_back(plm::compute_features(*set->find(id), samples));
  plm::plot::Provenance prov = plm::plot::make_provenance("plm-fit", argc, argv);
  for (const std::string& in : {stimuli, matrix, trials})
    if (std::filesystem::is_regular_file(in)) plm::plot::add_input(prov, in);
  prov.seeds = {{"seed", seed}};
  plm::Status s = plm::write_fit_outputs(ptrs, features, out, &prov);
  if (!s) return fail(s.error());
  std::printf("wrote %s/report.html, table files and metrics/ (%s)\n", out.c_str(), model.c_str());
  return 0;
}

// Last resort: an exception that escaped the validation at the boundaries is a
// bug, but the user still gets one line and exit 1, never an abort.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", "plm-fit", e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: internal error\n", "plm-fit");
  }
  return 1;
}
