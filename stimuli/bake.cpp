#include "stimuli/bake.h"

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "stimuli/gait_loop.h"
#include "stimuli/joint_map.h"
#include "stimuli/retarget.h"

namespace plm {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct ManifestReader {
  std::string file;
  InputError fail(const std::string& key, const std::string& msg) const { return {file, "key " + key, msg}; }
};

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

Result<ManifestEntry> read_entry(const ManifestReader& r, const json& w, const fs::path& root,
                                 const std::string& key) {
  if (!w.is_object()) return r.fail(key, "expected an object");
  static const std::set<std::string> known = {"id", "label", "file", "units", "up",
                                              "first_frame", "last_frame", "joint_map", "period_range"};
  for (const auto& item : w.items())
    if (!known.count(item.key())) return r.fail(key + "." + item.key(), "unknown key (expected one of id, label, file, units, up, first_frame, last_frame, joint_map, period_range)");
  ManifestEntry e;
  for (const char* k : {"id", "file"}) {
    if (!w.contains(k)) return r.fail(key + "." + k, "missing");
    if (!w[k].is_string() || w[k].get<std::string>().empty()) return r.fail(key + "." + k, "expected a non-empty string");
  }
  e.id = w["id"].get<std::string>();
  e.file = w["file"].get<std::string>();
  e.path = resolve(root, e.file);
  if (w.contains("label")) {
    if (!w["label"].is_string()) return r.fail(key + ".label", "expected a string");
    e.label = w["label"].get<std::string>();
  }
  if (w.contains("units")) {
    if (!w["units"].is_string()) return r.fail(key + ".units", "expected a string");
    const auto u = manifest_units(w["units"].get<std::string>());
    if (!u) return r.fail(key + ".units", "unknown units '" + w["units"].get<std::string>() + "' (expected auto, cm, m, in or cmu)");
    e.options.units = *u;
  }
  if (w.contains("up")) {
    const std::string up = w["up"].is_string() ? w["up"].get<std::string>() : "";
    if (up != "y" && up != "z" && up != "Y" && up != "Z") return r.fail(key + ".up", "expected \"y\" or \"z\"");
    e.options.up = (up == "z" || up == "Z") ? UpAxis::z : UpAxis::y;
  }
  if (w.contains("first_frame")) {
    if (!w["first_frame"].is_number_integer() || w["first_frame"].get<long long>() < 0)
      return r.fail(key + ".first_frame", "expected an integer >= 0");
    e.options.first_frame = static_cast<int>(std::min<long long>(w["first_frame"].get<long long>(), 1 << 30));
  }
  if (w.contains("last_frame")) {
    if (!w["last_frame"].is_number_integer() || w["last_frame"].get<long long>() < -1)
      return r.fail(key + ".last_frame", "expected an integer >= 0, or -1 for the last frame");
    e.options.last_frame = static_cast<int>(std::min<long long>(w["last_frame"].get<long long>(), 1 << 30));
    if (e.options.last_frame >= 0 && e.options.last_frame < e.options.first_frame)
      return r.fail(key + ".last_frame", "is before first_frame");
  }
  if (w.contains("joint_map")) {
    if (!w["joint_map"].is_string() || w["joint_map"].get<std::string>().empty())
      return r.fail(key + ".joint_map", "expected a non-empty string (path of a JSON joint map)");
    e.joint_map = w["joint_map"].get<std::string>();
    e.joint_map_path = resolve(root, e.joint_map);
  }
  if (w.contains("period_range")) {
    const json& p = w["period_range"];
    // Human gait cycles run from about 0.4 s (running) to a few seconds (a shuffle).
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number() ||
        !(p[0].get<double>() >= 0.2 && p[0].get<double>() < p[1].get<double>() && p[1].get<double>() <= 10.0))
      return r.fail(key + ".period_range", "expected [lo, hi] seconds with 0.2 <= lo < hi <= 10");
    e.period_min_s = p[0].get<double>();
    e.period_max_s = p[1].get<double>();
  }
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
  const ManifestReader r{path};
  std::ifstream in(path, std::ios::binary);
  if (!in) return InputError{path, "", "cannot open manifest"};
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    return InputError{path, "byte " + std::to_string(e.byte), "not valid JSON"};
  }
  if (!j.is_object()) return InputError{path, "", "expected a JSON object with \"walkers\""};
  Manifest m;
  m.path = path;
  const fs::path dir = fs::path(path).parent_path();
  if (j.contains("name")) {
    if (!j["name"].is_string()) return r.fail("name", "expected a string");
    m.name = j["name"].get<std::string>();
  } else {
    m.name = fs::path(path).stem().string();
  }
  fs::path root = dir;
  if (j.contains("mocap_root")) {
    if (!j["mocap_root"].is_string()) return r.fail("mocap_root", "expected a string (folder of the BVH files)");
    root = resolve(dir, j["mocap_root"].get<std::string>());
  }
  if (!j.contains("walkers")) return r.fail("walkers", "missing");
  if (!j["walkers"].is_array() || j["walkers"].empty()) return r.fail("walkers", "expected a non-empty array");
  std::set<std::string> ids;
  for (size_t i = 0; i < j["walkers"].size(); ++i) {
    const std::string key = "walkers[" + std::to_string(i) + "]";
    auto e = read_entry(r, j["walkers"][i], root, key);
    if (!e) return e.error();
    if (!ids.insert(e->id).second) return r.fail(key + ".id", "duplicate walker id '" + e->id + "'");
    m.walkers.push_back(std::move(*e));
  }
  return m;
}

Result<Clip> import_walk_on_mannequin(const std::string& bvh_path, const BvhImportOptions& options,
                                      const std::string& joint_map_path, std::string* convention) {
  if (!fs::exists(bvh_path)) return InputError{bvh_path, "", "no such BVH file"};
  auto bvh = import_bvh(bvh_path, options);
  if (!bvh) return bvh.error();
  auto map = joint_map_path.empty() ? detect_joint_map(bvh->clip.skeleton, bvh_path)
                                    : load_joint_map(joint_map_path, bvh->clip.skeleton);
  if (!map) return with_file(map.error(), joint_map_path.empty() ? bvh_path : joint_map_path);
  if (convention) *convention = map->convention;
  auto clip = retarget_to_mannequin(bvh->clip, *map);
  if (!clip) return with_file(clip.error(), bvh_path);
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
  w.source = {{"file", entry.file}, {"options", options}};
  return w;
}

Result<Walker> bake_bvh_file(const std::string& bvh_path) {
  ManifestEntry entry;
  entry.id = std::filesystem::path(bvh_path).stem().string();
  entry.file = bvh_path;
  entry.path = bvh_path;
  if (!std::filesystem::is_regular_file(bvh_path)) return InputError{bvh_path, "", "no such BVH file"};
  return bake_walker(entry);
}

namespace {

// One entry of a manifest; a missing file is the manifest's fault, so the error names the entry.
Result<Walker> bake_entry(const Manifest& manifest, size_t i) {
  const ManifestEntry& e = manifest.walkers[i];
  const std::string key = "key walkers[" + std::to_string(i) + "]";
  if (!fs::is_regular_file(e.path)) return InputError{manifest.path, key + ".file", "no such BVH file '" + e.path + "'"};
  if (!e.joint_map_path.empty() && !fs::is_regular_file(e.joint_map_path))
    return InputError{manifest.path, key + ".joint_map", "no such joint map file '" + e.joint_map_path + "'"};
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
