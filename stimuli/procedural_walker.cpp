#include "stimuli/procedural_walker.h"

namespace plm {

bool is_builtin_set_name(const std::string& name) { return name == "default21"; }

Result<StimulusSet> builtin_stimulus_set(const std::string& name) {
  return InputError{name, "", "built-in sets are not implemented yet"};
}

}  // namespace plm
