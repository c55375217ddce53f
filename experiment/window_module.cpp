#include "experiment/window_module.h"

#include <dlfcn.h>

#include <filesystem>
#include <memory>
#include <mutex>

namespace plm::experiment {
namespace {

struct LoadedHooks {
  WindowHooks hooks;
  InputError error;  // why the module did not load (unused when it did)
};

// dlerror's text without the path it starts with (the message names the file).
std::string load_failure(const std::string& path) {
  const char* why = dlerror();
  std::string text = why ? why : "unknown reason";
  if (text.rfind(path + ": ", 0) == 0) text = text.substr(path.size() + 2);
  return text;
}

std::filesystem::path executable_folder() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : self.parent_path();
}

// dlopen the first candidate that exists; its entry fills the hooks. The
// handle stays open for the process (the hooks' code lives in it).
LoadedHooks load_module(const std::vector<std::string>& candidates) {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("PLM_WINDOW_MODULE"); env && *env) paths.push_back(env);
  else
    for (const std::string& c : candidates) paths.push_back((executable_folder() / c).lexically_normal().string());
  LoadedHooks out;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) continue;
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      out.error = InputError{path, "", "the window front end does not load (" + load_failure(path) + ")"};
      return out;
    }
    auto entry = reinterpret_cast<WindowModuleEntry>(dlsym(handle, kWindowModuleEntry));
    if (!entry) {
      out.error = InputError{path, "", std::string("not a plm-experiment window module (no ") + kWindowModuleEntry + ")"};
      return out;
    }
    entry(&out.hooks);
    return out;
  }
  out.error = InputError{paths.empty() ? "" : paths.front(), "",
                         "the window front end plm-experiment-window.so is not installed (no such file)"};
  return out;
}

}  // namespace

WindowHooks window_hooks_from_module(std::vector<std::string> candidates) {
  // One load per process, on first use, shared by the hooks.
  struct Shared {
    std::vector<std::string> candidates;
    std::once_flag once;
    LoadedHooks loaded;
    const LoadedHooks& get() {
      std::call_once(once, [this] { loaded = load_module(candidates); });
      return loaded;
    }
  };
  auto shared = std::make_shared<Shared>();
  shared->candidates = std::move(candidates);
  auto fail = [shared] { return shared->get().error; };
  WindowHooks h;
  h.run_session = [shared, fail](const WindowRequest& r, const StimulusSet& set, const StudyConfig& c,
                                 TrialScheduler& s, Responder* o,
                                 const std::function<void(const DisplayReport&)>& ready,
                                 const std::atomic<bool>& stop) -> Result<int> {
    const LoadedHooks& m = shared->get();
    if (!m.hooks.run_session) return fail();
    return m.hooks.run_session(r, set, c, s, o, ready, stop);
  };
  h.run_preview = [shared, fail](const WindowRequest& r, const StimulusSet& set, const StudyConfig& c,
                                 const std::vector<std::string>& ids, int frames) -> Status {
    const LoadedHooks& m = shared->get();
    if (!m.hooks.run_preview) return fail();
    return m.hooks.run_preview(r, set, c, ids, frames);
  };
  h.run_frame_benchmark = [shared, fail](const WindowRequest& r, const StimulusSet& set, const StudyConfig& c,
                                         int frames) -> Status {
    const LoadedHooks& m = shared->get();
    if (!m.hooks.run_frame_benchmark) return fail();
    return m.hooks.run_frame_benchmark(r, set, c, frames);
  };
  h.run_check = [shared, fail](const WindowRequest& r, const StimulusSet& set,
                               const StudyConfig& c) -> Result<std::vector<CheckRow>> {
    const LoadedHooks& m = shared->get();
    if (!m.hooks.run_check) return fail();
    return m.hooks.run_check(r, set, c);
  };
  return h;
}

}  // namespace plm::experiment
