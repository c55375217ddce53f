#pragma once
// Retargeting a source clip onto the mannequin by aligning bone directions in
// the global frame (see retarget.cpp for the steps).
#include "stimuli/clip.h"
#include "stimuli/joint_map.h"
#include "stimuli/result.h"

namespace plm {

// Retargets a source clip (metres, Y up) onto mannequin_skeleton(): bone directions are
// aligned in the global frame (so T-pose / A-pose / bones along other axes give the same
// result), twist kept where the source has it, root trajectory scaled by the ratio of
// mannequin_leg_length() to the source leg length. Output clip: mannequin skeleton,
// same frame rate and frame count, world frame (walk-in-place is done later).
Result<Clip> retarget_to_mannequin(const Clip& source, const JointMap& map);

// Hip-to-ankle length of the source's legs in its rest pose (skeleton units, metres once
// imported), averaged over both sides; 0 when the map lacks a leg joint.
double source_leg_length(const Skeleton& source, const JointMap& map);

}  // namespace plm
