// plm-stimuli: bake stimulus sets from BVH, write the built-in set, show a
// set's table, draw motion maps. Parsing here; the work is in the library.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <optional>

#include "plm/version.h"
#include "plot/stimuli_motion_map.h"
#include "stimuli/bake.h"
#include "stimuli/cli_conventions.h"
#include "stimuli/procedural_walker.h"
#include "stimuli/stimulus_info.h"

namespace {

// Bad input: one line on stderr, exit code 2.
int fail(const plm::InputError& e) {
  std::cerr << e.to_string() << "\n";
  return 2;
}

int save(const plm::StimulusSet& set, const std::string& out) {
  auto s = plm::save_stimulus_set(set, out);
  if (!s) return fail(s.error());
  std::cout << "wrote " << out << " (" << set.walkers.size() << " walkers, hash " << set.hash << ")\n";
  return 0;
}

// Every refused walker gets its line. Without --keep-going any refusal means exit 2 and no
// file; with it the rest are written and the refused ones listed as skipped.
int bake_all(const plm::Manifest& m, bool keep_going, const std::string& out) {
  const plm::BakeReport r = plm::bake_manifest_report(m);
  const bool write = r.refused.empty() || (keep_going && !r.set.walkers.empty());
  for (size_t i = 0; i < r.refused.size(); ++i)
    std::cerr << r.refused[i].to_string() << (write ? " (walker '" + r.refused_ids[i] + "' skipped)" : "") << "\n";
  if (!write) return 2;
  return save(r.set, out);
}

// The manifest's import options, for a BVH take given to motion-map.
void add_take_options(CLI::App* sub, plm::TakeOptionText& t) {
  sub->add_option("--joint-map", t.joint_map, "JSON joint map for a BVH take (default: detect from the joint names)");
  sub->add_option("--units", t.units, "length units of a BVH take: auto, m, cm, in or cmu")->default_str("auto");
  sub->add_option("--up", t.up, "up axis of a BVH take: y or z")->default_str("y");
  sub->add_option("--first-frame", t.first_frame, "first frame of a BVH take to use (file numbering, default 0)");
  sub->add_option("--last-frame", t.last_frame, "last frame of a BVH take to use (default -1: the last)");
  sub->add_option("--period-range", t.period_range, "gait-cycle search range LO HI in seconds (default 0.6 3.0)")
      ->expected(2);
}

bool is_subcommand(const std::string& s) {
  return s == "builtin" || s == "info" || s == "bake" || s == "motion-map";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"plm-stimuli: prepare walking stimuli (bake BVH takes into a looping stimulus set on the "
               "mannequin, write the built-in set, show a set, draw motion maps)"};
  app.set_version_flag("--version", std::string("plm-stimuli ") + plm::kVersion);
  app.require_subcommand(1);

  std::string builtin_name, out;
  auto* builtin = app.add_subcommand("builtin", "write a built-in procedural set (default21) to a file");
  builtin->add_option("name", builtin_name, "built-in set name (default21)")->required();
  builtin->add_option("--out", out, "stimulus-set file to write")->required();

  std::string info_set;
  auto* info = app.add_subcommand("info", "print a set's walkers (id, label, period, frames, seam error) and hash");
  info->add_option("set", info_set, "stimulus-set file or built-in set name")->required();

  std::string manifest;
  bool keep_going = false;
  auto* bake = app.add_subcommand("bake", "bake the BVH takes of a manifest into a stimulus set");
  bake->add_option("--manifest", manifest, "manifest JSON (see docs/plm-stimuli.md)")->required();
  bake->add_option("--out", out, "stimulus-set file to write")->required();
  bake->add_flag("--keep-going", keep_going,
                 "write the walkers that baked and list the refused ones on stderr (exit 0 if any baked)");

  std::string map_a, map_b, map_set, map_out;
  auto* mm = app.add_subcommand("motion-map", "draw the motion map of A against itself or against B as a PNG");
  mm->add_option("a", map_a, "walker id of --stimuli, or a BVH file")->required();
  mm->add_option("b", map_b, "second walker id or BVH file (optional)");
  mm->add_option("--stimuli", map_set, "stimulus-set file or built-in set name holding the walkers");
  mm->add_option("--out", map_out, "figure to write: X.png also writes X.svg and X.pdf")->required();
  std::string map_scale = "own";
  double map_scale_max = 0.3;
  mm->add_option("--scale", map_scale, "colour scale: own (0 to this map's maximum) or shared (0 to --scale-max)")
      ->check(CLI::IsMember({"own", "shared"}))
      ->capture_default_str();
  mm->add_option("--scale-max", map_scale_max, "top of the shared colour scale, metres")
      ->check(CLI::Range(1e-6, 100.0))
      ->capture_default_str();
  plm::TakeOptionText take_text;
  add_take_options(mm, take_text);

  // CLI11 would report a mistyped subcommand as a missing one; name it instead.
  if (argc > 1 && argv[1][0] != '-' && !is_subcommand(argv[1])) {
    const std::string best = plm::cli::closest_name(argv[1], {"builtin", "info", "bake", "motion-map"});
    std::cerr << "plm-stimuli: unknown command '" << argv[1] << "'"
              << (best.empty() ? " (commands: builtin, info, bake, motion-map)" : " (did you mean '" + best + "'?)")
              << "; see plm-stimuli --help\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "plm-stimuli: " << plm::cli::usage_line(app, e, std::vector<std::string>(argv + 1, argv + argc))
              << " (see plm-stimuli --help)\n";
    return 2;
  }

  try {
    if (*builtin) {
      auto set = plm::builtin_stimulus_set(builtin_name);
      if (!set) return fail(set.error());
      return save(*set, out);
    }
    if (*info) {
      auto set = plm::open_stimulus_set(info_set);
      if (!set) return fail(set.error());
      std::cout << plm::format_stimulus_set_info(*set);
      for (const plm::InputError& w : plm::stimulus_set_warnings(*set, info_set)) std::cerr << w.to_string() << "\n";
      return 0;
    }
    if (*bake) {
      auto m = plm::load_manifest(manifest);
      if (!m) return fail(m.error());
      return bake_all(*m, keep_going, out);
    }
    if (*mm) {
      std::optional<plm::StimulusSet> set;
      if (!map_set.empty()) {
        auto s = plm::open_stimulus_set(map_set);
        if (!s) return fail(s.error());
        set = std::move(*s);
      }
      auto take = plm::parse_take_options(take_text);
      if (!take) return fail(take.error());
      auto a = plm::motion_map_clip(map_a, set ? &*set : nullptr, *take);
      if (!a) return fail(a.error());
      std::optional<plm::Clip> b;
      if (!map_b.empty()) {
        auto c = plm::motion_map_clip(map_b, set ? &*set : nullptr, *take);
        if (!c) return fail(c.error());
        b = std::move(*c);
      }
      // Figures come from the plotting module; the stimuli library draws none.
      plm::set_motion_map_writer(plm::plot::motion_map_writer(
          map_scale == "shared" ? plm::plot::MapScale::shared : plm::plot::MapScale::own, map_scale_max));
      std::string what;
      auto s = plm::write_motion_map_figure(*a, b ? &*b : nullptr, map_out, &what, take->gait);
      if (!s) return fail(s.error());
      std::cout << "wrote " << map_out << ": " << what << "\n";
      return 0;
    }
  } catch (const std::exception& e) {
    // Not bad input: a bug. Still one line, but a distinct exit code.
    std::cerr << "plm-stimuli: internal error: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "plm-stimuli: internal error\n";
    return 1;
  }
  return 2;
}
