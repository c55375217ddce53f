#include "stimuli/builtin/builtin_summary.h"

namespace plm {
namespace {
// Defines baked_default21(): written at build time (write_builtin_summary.cpp).
#include "default21_summary.inc"
}  // namespace

Result<StimulusSetSummary> builtin_stimulus_set_summary(const std::string& name) {
  if (name != "default21")
    return InputError{name, "", "unknown built-in stimulus set (built-in sets: default21)"};
  return baked_default21();
}

}  // namespace plm
