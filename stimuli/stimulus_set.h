#pragma once
// A stimulus set: looping walk-in-place clips on the mannequin, one per
// walker, with a content hash that sessions and fitted metrics record.
//
// File format (JSON, documented in docs/plm-stimuli.md, "Stimulus-set file"):
//   {"format": "plm-stimulus-set", "version": 1, "name": "...",
//    "skeleton": {"names": [...], "parents": [...], "offsets": [[x,y,z]...],
//                 "end_offsets": [[x,y,z]...]},
//    "style_names": [...],
//    "walkers": [{"id": "M1", "label": "male", "source": {...},
//                 "style": [...], "frame_rate": 120, "period": 1.1,
//                 "seam_error": 0.6,
//                 "frames": [[tx,ty,tz, w,x,y,z (per joint)...], ...]}],
//    "hash": "<sha256 hex of the content>"}
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stimuli/clip.h"
#include "stimuli/result.h"

namespace plm {

struct Walker {
  std::string id;         // "M1", "F3", or the manifest's id
  std::string label;      // "male", "female", ... or "" when unknown
  nlohmann::json source;  // {"file": ..., "options": {...}} or {"generator": {...}}
  std::vector<double> style;  // style vector (procedural walkers), may be empty
  double period = 0.0;        // seconds per gait cycle (two steps)
  double seam_error = 0.0;    // pose jump at the wrap / median frame-to-frame change
  // One gait cycle on the mannequin in the walk-in-place display frame; the
  // frame after the last is frame 0 again. loop.skeleton is the set's.
  Clip loop;
};

struct StimulusSet {
  std::string name;
  std::vector<std::string> style_names;  // names of the style vector entries
  std::vector<Walker> walkers;
  std::string hash;  // filled by compute_hash / on load

  const Walker* find(const std::string& id) const;
  std::vector<std::string> ids() const;
};

// SHA-256 over the skeleton and every walker's id, label, frame rate and
// frame values (as IEEE doubles, little-endian), in order.
std::string compute_stimulus_set_hash(const StimulusSet& set);

// Walker metadata (id, label, period, frames, style) as JSON; sessions store it.
nlohmann::json walker_metadata(const StimulusSet& set);

Status save_stimulus_set(const StimulusSet& set, const std::string& path);
// Validates structure, sizes, finite numbers, unit quaternions and the hash.
Result<StimulusSet> load_stimulus_set(const std::string& path);

// Either a stimulus-set file, or the name of a built-in set ("default21").
Result<StimulusSet> open_stimulus_set(const std::string& path_or_builtin);

}  // namespace plm
