#include "stimuli/bake.h"

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "stimuli/bvh_import.h"
#include "stimuli/gait_loop.h"
#include "stimuli/json_reader.h"
#include "stimuli/joint_map.h"
#include "stimuli/retarget.h"
#include "stimuli/walk_check.h"

namespace plm {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Resolves `p` against `base` unless it is absolute.
std::string resolve(const fs::path& base, const std::string& p) {
  const fs::path path(p);
  return (path.is_absolute() ? path : base / path).lexically_normal().string();
}

// Manifest unit names: the BVH importer's plus "auto".
std::optional<LengthUnit> manifest_units(const std::string& text) {
  if (text == "auto") return LengthUnit::automatic;
  return parse_length_unit(text);
}

// One walker of a manifest; `r` is that walker's object reader.
ManifestEntry read_entry(JsonObjectReader& r, const fs::path& root) {
  ManifestEntry e;
  r.required("id").required("file");
  r.nonempty_string("id", e.id);
  r.nonempty_string("file", e.file);
  r.string("label", e.label);
  std::string units, up, joint_map;
  r.string("units", units);
  if (!units.empty()) {
    if (const auto u = manifest_units(units)) e.options.units = *u;
    else r.fail("units", "unknown units '" + printable(units.substr(0, 40)) + "' (expected auto, cm, m, in or cmu)");
  }
  if (r.has("up")) {
    r.string("up", up);
    if (up == "z" || up == "Z") e.options.up = UpAxis::z;
    else if (up != "y" && up != "Y") r.fail("up", "expected \"y\" or \"z\"");
  }
  // Frame numbers above 2^30 are no real take; capping keeps them in an int.
  r.integer("first_frame", e.options.first_frame, 0, 1 << 30);
  r.integer("last_frame", e.options.last_frame, -1, 1 << 30);
  if (e.options.last_frame >= 0 && e.options.last_frame < e.options.first_frame)
    r.fail("last_frame", "is before first_frame");
  r.nonempty_string("joint_map", e.joint_map);
  if (const nlohmann::json* p = r.value("period_range")) {
    // Human gait cycles run from about 0.4 s (running) to a few seconds (a shuffle).
    if (!p->is_array() || p->size() != 2 || !(*p)[0].is_number() || !(*p)[1].is_number() ||
        !((*p)[0].get<double>() >= 0.2 && (*p)[0].get<double>() < (*p)[1].get<double>() && (*p)[1].get<double>() <= 10.0))
      r.fail("period_range", "expected [lo, hi] seconds with 0.2 <= lo < hi <= 10");
    else e.period_min_s = (*p)[0].get<double>(), e.period_max_s = (*p)[1].get<double>();
  }
  if (!e.file.empty()) e.path = resolve(root, e.file);
  if (!e.joint_map.empty()) e.joint_map_path = resolve(root, e.joint_map);
  return e;
}

const char* up_name(UpAxis up) { return up == UpAxis::z ? "z" : "y"; }

// An error from a later stage that does not name a file gets the BVH's path.
InputError with_file(InputError e, const std::string& path) {
  if (e.file.empty()) e.file = path;
  return e;
}

}  // namespace

Result<Manifest> load_manifest(const std::string& path) {
  auto j = read_json_file(path, "manifest");
  if (!j) return j.error();
  if (!j->is_object()) return InputError{path, "", "expected a JSON object with \"walkers\""};
  JsonObjectReader r(*j, path);
  r.required("walkers");
  Manifest m;
  m.path = path;
  m.name = fs::path(path).stem().string();
  r.string("name", m.name);
  const fs::path dir = fs::path(path).parent_path();
  std::string mocap_root;
  r.string("mocap_root", mocap_root);
  const fs::path root = mocap_root.empty() ? dir : fs::path(resolve(dir, mocap_root));
  if (const nlohmann::json* w = r.value("walkers"); w && (!w->is_array() || w->empty()))
    return InputError{path, "key walkers", "expected a non-empty array"};
  std::set<std::string> ids;
  r.objects("walkers", [&](JsonObjectReader& w, const std::string& /*key*/) {
    ManifestEntry e = read_entry(w, root);
    if (w.failed()) return;
    if (!ids.insert(e.id).second) return w.fail("id", "duplicate walker id '" + printable(e.id.substr(0, 40)) + "'");
    m.walkers.push_back(std::move(e));
  });
  if (auto e = r.finish()) return *e;
  return m;
}

namespace {

// How a take was read, for the plausibility check's hints.
WalkContext walk_context(const BvhClip& bvh, const JointMap& map, const BvhImportOptions& options) {
  WalkContext c;
  c.up = options.up;
  c.units = bvh.unit_used;
  c.units_given = options.units != LengthUnit::automatic;
  c.source_leg_m = source_leg_length(bvh.clip.skeleton, map);
  c.convention = map.convention;
  return c;
}

// The frames a take used, numbered as in the file: "frames 1..343".
std::string frame_span(const BvhClip& bvh, const BvhImportOptions& options) {
  const int last = options.last_frame < 0 ? bvh.frames_in_file - 1 : options.last_frame;
  return "frames " + std::to_string(options.first_frame) + ".." + std::to_string(last);
}

}  // namespace

Result<Clip> import_walk_on_mannequin(const std::string& bvh_path, const BvhImportOptions& options,
                                      const std::string& joint_map_path, std::string* convention) {
  auto bvh = import_bvh(bvh_path, options);
  if (!bvh) return bvh.error();
  auto map = joint_map_path.empty() ? detect_joint_map(bvh->clip.skeleton, bvh_path)
                                    : load_joint_map(joint_map_path, bvh->clip.skeleton);
  if (!map) return with_file(map.error(), joint_map_path.empty() ? bvh_path : joint_map_path);
  if (convention) *convention = map->convention;
  auto clip = retarget_to_mannequin(bvh->clip, *map);
  if (!clip) return with_file(clip.error(), bvh_path);
  if (auto s = check_walk_plausibility(*clip, walk_context(*bvh, *map, options)); !s)
    return InputError{bvh_path, frame_span(*bvh, options), s.error().message};
  return std::move(*clip);
}

Result<Walker> bake_walker(const ManifestEntry& entry) {
  std::string convention;
  auto clip = import_walk_on_mannequin(entry.path, entry.options, entry.joint_map_path, &convention);
  if (!clip) return clip.error();
  GaitLoopOptions gait;
  gait.min_period_s = entry.period_min_s;
  gait.max_period_s = entry.period_max_s;
  gait.frame_number_base = entry.options.first_frame;
  auto loop = make_gait_loop(*clip, gait);
  if (!loop) return with_file(loop.error(), entry.path);
  // Recorded frames are the file's own numbers, like first_frame and last_frame.
  const int base = entry.options.first_frame;
  Walker w;
  w.id = entry.id;
  w.label = entry.label;
  w.period = loop->period_s;
  w.seam_error = loop->seam_error;
  w.loop = std::move(loop->loop);
  json options = {{"units", to_string(entry.options.units)},
                  {"up", up_name(entry.options.up)},
                  {"first_frame", entry.options.first_frame},
                  {"last_frame", entry.options.last_frame},
                  {"joint_map", entry.joint_map.empty() ? json(convention) : json(entry.joint_map)},
                  {"period_range", {entry.period_min_s, entry.period_max_s}},
                  {"loop_start_frame", loop->start_frame + base},
                  {"steady_stretch", {loop->stretch_first + base, loop->stretch_last + base}}};
  w.source = nlohmann::json{{"file", entry.file}, {"options", options}}.dump();
  return w;
}

Result<Walker> bake_bvh_file(const std::string& bvh_path) {
  ManifestEntry entry;
  entry.id = std::filesystem::path(bvh_path).stem().string();
  entry.file = bvh_path;
  entry.path = bvh_path;
  if (auto s = check_input_file(bvh_path, "BVH file"); !s) return s.error();
  return bake_walker(entry);
}

namespace {

// A file named by a manifest key that is missing or not a regular file: the manifest's fault, so
// the error names the key ("no such BVH file 'a.bvh'", "'takes': a directory, expected a BVH file").
std::optional<InputError> check_manifest_file(const Manifest& manifest, const std::string& key,
                                              const std::string& path, const std::string& what) {
  const Status s = check_input_file(path, what);
  if (s) return std::nullopt;
  const std::string& m = s.error().message;
  const std::string quoted = "'" + printable(path) + "'";
  return InputError{manifest.path, key, m.rfind("no such", 0) == 0 ? m + " " + quoted : quoted + ": " + m};
}

// One entry of a manifest; a missing file is the manifest's fault, so the error names the entry.
Result<Walker> bake_entry(const Manifest& manifest, size_t i) {
  const ManifestEntry& e = manifest.walkers[i];
  const std::string key = "key walkers[" + std::to_string(i) + "]";
  if (auto bad = check_manifest_file(manifest, key + ".file", e.path, "BVH file")) return *bad;
  if (!e.joint_map_path.empty())
    if (auto bad = check_manifest_file(manifest, key + ".joint_map", e.joint_map_path, "joint map file")) return *bad;
  return bake_walker(e);
}

}  // namespace

Result<StimulusSet> bake_manifest(const Manifest& manifest) {
  StimulusSet set;
  set.name = manifest.name;
  for (size_t i = 0; i < manifest.walkers.size(); ++i) {
    auto w = bake_entry(manifest, i);
    if (!w) return w.error();
    set.walkers.push_back(std::move(*w));
  }
  set.hash = compute_stimulus_set_hash(set);
  return set;
}

BakeReport bake_manifest_report(const Manifest& manifest) {
  BakeReport report;
  report.set.name = manifest.name;
  for (size_t i = 0; i < manifest.walkers.size(); ++i) {
    auto w = bake_entry(manifest, i);
    if (w) {
      report.set.walkers.push_back(std::move(*w));
    } else {
      report.refused.push_back(w.error());
      report.refused_ids.push_back(manifest.walkers[i].id);
    }
  }
  report.set.hash = compute_stimulus_set_hash(report.set);
  return report;
}

}  // namespace plm
