#pragma once
// Reading session databases (files, folders of them, merged files) into one Study.
#include <string>
#include <vector>

#include "analysis/study.h"
#include "stimuli/result.h"

namespace plm::analysis {

// Expands folders into their *.sqlite files (recursively, sorted); files are
// kept as given. Fails on an empty list or a folder without databases.
Result<std::vector<std::string>> expand_inputs(const std::vector<std::string>& inputs);

// Opens every database read-only through the schema layer (SQLite, integrity,
// known schema version, newer refused), reads every session in it, and
// requires one stimulus set across all inputs: a mix is refused with the files
// of each set listed. The same session uuid seen twice counts once (the copy
// with more attempts is kept) and adds a warning. A session with a trial
// answered twice is refused as damaged, naming the file and the trial.
//   inputs  session files and folders, as the user gave them
Result<Study> load_study(const std::vector<std::string>& inputs);

}  // namespace plm::analysis
