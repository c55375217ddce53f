#pragma once
// The procedural gait generator and the built-in set default21.
// (Interface fixed here; implementation in procedural_walker.cpp.)
#include <string>

#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm {

bool is_builtin_set_name(const std::string& name);  // "default21"

// The built-in set: 21 walkers M1..M14, F1..F7, deterministic.
Result<StimulusSet> builtin_stimulus_set(const std::string& name);

}  // namespace plm
