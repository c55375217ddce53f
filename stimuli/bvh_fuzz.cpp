// libFuzzer target for the BVH parser: any bytes must give a clip or an
// InputError, never a crash, hang or sanitizer report. Built by scripts/fuzz.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "stimuli/bvh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = plm::parse_bvh(text, "fuzz.bvh");
  if (r.ok()) {
    // A parsed clip is internally consistent.
    const plm::Clip& c = r->clip;
    if (!c.skeleton.validate().empty() || c.frames.empty()) __builtin_trap();
    for (const plm::Pose& p : c.frames)
      if (static_cast<int>(p.local_rotations.size()) != c.skeleton.joint_count()) __builtin_trap();
  } else if (r.error().to_string().empty()) {
    __builtin_trap();
  }
  return 0;
}
