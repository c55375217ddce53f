#pragma once
// A stimulus set: looping walk-in-place clips on the mannequin, one per
// walker, with a content hash that sessions and fitted metrics record.
//
// File format (JSON, documented in docs/plm-stimuli.md, "Stimulus-set file"):
//   {"format": "plm-stimulus-set", "version": 2, "name": "...",
//    "skeleton": {"names": [...], "parents": [...], "offsets": [[x,y,z]...],
//                 "end_offsets": [[x,y,z]...]},
//    "style_names": [...],
//    "walkers": [{"id": "M1", "label": "male", "source": {...},
//                 "style": [...], "frame_rate": 120, "period": 1.1,
//                 "seam_error": 0.6,
//                 "frames": {"encoding": "base64-f64le", "count": N,
//                            "values_per_frame": 3 + 4·#J, "data": "..."}}],
//    "hash": "<sha256 hex of the content>"}
// Version 2 packs each walker's frames [tx,ty,tz, w,x,y,z per joint] as
// little-endian doubles in one base64 string; version 1 (still read) wrote
// them as arrays of numbers, which took most of a session's start-up to parse.
// Part of the runtime (plm_core): no JSON library in this header.
#include <string>
#include <vector>

#include "stimuli/clip.h"
#include "stimuli/result.h"

namespace plm {

struct Walker {
  std::string id;         // "M1", "F3", or the manifest's id
  std::string label;      // "male", "female", ... or "" when unknown
  // JSON object text: {"file": ..., "options": {...}} or {"generator": {...}};
  // "" when unknown. Written into the file as an object.
  std::string source;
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

// Walker metadata (id, label, period, frames, style, source) as the text of
// a JSON array; sessions store it.
std::string walker_metadata(const StimulusSet& set);

// A set as a study session records it, without its frames: the ids, labels
// and style vectors a style or matrix observer reads, the content hash and the
// walker metadata a session database stores. A headless session with such an
// observer needs nothing more, and the built-in set's summary is baked at
// build time (stimuli/builtin/builtin_summary.h), so it generates no frames.
struct WalkerSummary {
  std::string id, label;
  std::vector<double> style;  // may be empty
};
struct StimulusSetSummary {
  std::string name;
  std::vector<std::string> style_names;
  std::vector<WalkerSummary> walkers;
  std::string hash;             // compute_stimulus_set_hash of the set
  std::string walker_metadata;  // walker_metadata() of the set

  std::vector<std::string> ids() const;
};
StimulusSetSummary summarize(const StimulusSet& set);

// Writes format version 2 (packed frames), or 1 (frames as number arrays,
// for readers of older plm versions).
Status save_stimulus_set(const StimulusSet& set, const std::string& path, int version = 2);
// Reads versions 1 and 2. Validates structure, sizes, finite numbers, unit
// quaternions and the hash.
Result<StimulusSet> load_stimulus_set(const std::string& path);

}  // namespace plm
