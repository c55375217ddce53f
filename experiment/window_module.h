#pragma once
// The window front end (experiment/gl/) as a module that plm-experiment
// loads only when a window is asked for: a headless session then starts
// without GLFW, X11, OpenGL and cairo (23 shared libraries, about a third of
// a headless start-up; docs/plm-experiment.md).
//
// The module (plm-experiment-window.so, beside the tool in a build, in
// <libdir>/plm installed) exports kWindowModuleEntry, which fills a
// WindowHooks; the plm code it calls is the tool's own (exported by it).
#include <string>

#include "experiment/experiment_app.h"

namespace plm::experiment {

// extern "C" void plm_experiment_window_hooks(WindowHooks*)
inline constexpr const char* kWindowModuleEntry = "plm_experiment_window_hooks";
using WindowModuleEntry = void (*)(WindowHooks*);

// Hooks that load the module on their first call and forward to it. Where
// it is: $PLM_WINDOW_MODULE when set, else each of `candidates` (paths
// relative to the running executable's folder) in turn. A module that will
// not load makes each hook return one error line naming the file and why.
WindowHooks window_hooks_from_module(std::vector<std::string> candidates);

}  // namespace plm::experiment
