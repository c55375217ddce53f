#pragma once
// The stimulus set as the browser draws it (GET /api/v1/stimuli): the lab's
// wooden mannequin as data (experiment/mannequin_model.h: its parts, unit
// meshes, light and shader sources, so the page draws the figure the lab
// renderer draws), and for every walker its loop as the global pose of each
// joint per frame (forward kinematics done here once), with the study's
// camera and colours.
//
//   {"set": name, "hash": sha256,
//    "mannequin": {"joints": J, "joint_names": [...],
//                  "segments": [[from, to, r0_m, r1_m, shade], ...],
//                  "blobs": [[joint, cx, cy, cz, rx, ry, rz, shade], ...], "big_blobs": 4,
//                  "meshes": {"sphere"|"ball"|"cylinder"|"quad":
//                             {"vertices": base64 float32 x 6 per vertex, "indices": base64 uint32}},
//                  "shaders": {"body_vertex", "body_fragment", "floor_vertex", "floor_fragment"},
//                  "light": {key_colour, fill_colour, sky, ground, key_direction, fill_direction}},
//    "walkers": [{"id", "label", "frame_rate", "frames": F,
//                 "pose": base64 of F x J x 7 little-endian float32: position (metres, Y up,
//                         facing +Z) and global rotation quaternion (w, x, y, z)}],
//    "camera": {distance_m, height_m, target_height_m, fov_deg, yaw_deg},
//    "colours": {background, selection, text, floor, wood, wood_light, wood_dark}}
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/study_config.h"
#include "stimuli/stimulus_set.h"

namespace plm::serve {

nlohmann::json stimulus_payload(const StimulusSet& set, const experiment::StudyConfig& config);

}  // namespace plm::serve
