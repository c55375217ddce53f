#pragma once
// The built-in sets' summaries (stimulus_set.h: ids, labels, styles, content
// hash and walker metadata), baked into the program at build time by
// write_builtin_summary.cpp, which runs the procedural generator itself. So
// the summary is the generated set's by construction, and a headless session
// with a style or matrix observer starts without generating a frame (about
// a third of its start-up).
#include <string>

#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm {

// The same as summarize(*builtin_stimulus_set(name)); an error for an unknown name.
Result<StimulusSetSummary> builtin_stimulus_set_summary(const std::string& name);

}  // namespace plm
