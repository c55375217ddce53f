#pragma once
// The stimulus set as the browser draws it (GET /api/v1/stimuli): for every
// walker its loop as world positions of the mannequin's joints and end sites
// (forward kinematics done here once, so the client needs no skeleton maths),
// and the capsules between them that make the figure, with the study's
// camera and colours. A simpler figure than the lab renderer's tapered,
// jointed wooden mannequin, on the same motion, camera and colours.
//
//   {"set": name, "hash": sha256, "points": P, "point_names": [...],
//    "capsules": [[a, b, radius_m], ...],
//    "walkers": [{"id", "label", "frame_rate", "frames": F,
//                 "positions": base64 of F x P x 3 little-endian float32, metres}],
//    "camera": {distance_m, height_m, target_height_m, fov_deg, yaw_deg},
//    "colours": {background, selection, text, floor, wood}}
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/study_config.h"
#include "stimuli/stimulus_set.h"

namespace plm::serve {

nlohmann::json stimulus_payload(const StimulusSet& set, const experiment::StudyConfig& config);

}  // namespace plm::serve
