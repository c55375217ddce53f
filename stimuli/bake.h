#pragma once
// Baking a stimulus set from motion capture: a manifest lists BVH takes with
// ids, labels and import options; each take is imported, retargeted onto the
// mannequin, looped (period detection + blend) and stored as one Walker.
//
// Manifest (JSON, documented in docs/plm-stimuli.md):
//   {"name": "my-set", "mocap_root": "optional/base/dir",
//    "walkers": [{"id": "C07a", "label": "unknown", "file": "cmu-mb/07_01.bvh",
//                 "units": "auto|cm|m|in|cmu", "up": "y|z",
//                 "first_frame": 1, "last_frame": -1, "joint_map": "map.json",
//                 "period_range": [0.6, 3.0]}]}
// Relative paths are relative to the manifest's folder; "file" and
// "joint_map" are relative to mocap_root when it is given.
#include <string>
#include <vector>

#include "stimuli/bvh_import.h"
#include "stimuli/clip.h"
#include "stimuli/gait_loop.h"
#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm {

struct ManifestEntry {
  std::string id;
  std::string label;          // "" when not given
  std::string file;           // as written in the manifest
  std::string path;           // resolved path of the BVH file
  std::string joint_map;      // as written, "" = detect the convention from the joint names
  std::string joint_map_path; // resolved, "" when not given
  BvhImportOptions options;   // units, up axis, frame range
  double period_min_s = GaitLoopOptions{}.min_period_s;  // gait-cycle search range ("period_range")
  double period_max_s = GaitLoopOptions{}.max_period_s;
};

struct Manifest {
  std::string path;  // the manifest file itself (for error messages)
  std::string name;  // the set's name
  std::vector<ManifestEntry> walkers;
};

// Reads and validates a manifest; errors name the manifest and the key
// ("M.json:key walkers[2].units: unknown units 'ft' ..."). Does not open the BVH files.
Result<Manifest> load_manifest(const std::string& path);

// A BVH take on the mannequin, in the world frame (not yet looped): import,
// joint map (detected, or loaded from joint_map_path when not empty), retarget,
// then check_walk_plausibility (walk_check.h): an implausible result (wrong up
// axis or units, left and right swapped) is refused as
// "<bvh>:frames A..B: <what is wrong>: <likely cause and option>".
// `convention` receives the joint-map convention used when not null.
Result<Clip> import_walk_on_mannequin(const std::string& bvh_path, const BvhImportOptions& options,
                                      const std::string& joint_map_path = "",
                                      std::string* convention = nullptr);

// One manifest entry baked into a looping walker (loop frames, period, seam error,
// source = {"file", "options"}).
Result<Walker> bake_walker(const ManifestEntry& entry);

// A single BVH take baked on the fly with the default import options (units
// detected, Y up, joint map detected); the walker's id is the file's stem.
Result<Walker> bake_bvh_file(const std::string& bvh_path);

// Every entry of the manifest, in order; fails with the first refused walker's error.
Result<StimulusSet> bake_manifest(const Manifest& manifest);

// Every entry tried, so one run reports every refused walker: `set` holds those that
// baked (hash over them), `refused` one error per refused walker, in manifest order.
struct BakeReport {
  StimulusSet set;
  std::vector<InputError> refused;
  std::vector<std::string> refused_ids;
};
BakeReport bake_manifest_report(const Manifest& manifest);

}  // namespace plm
