#pragma once
// BVH (Biovision hierarchy) import: one pass over the text, any channel order,
// units converted to metres, Z-up files turned to Y up, degrees to radians.
#include <string>
#include <optional>
#include <string_view>

#include "stimuli/clip.h"
#include "stimuli/input_file.h"  // check_input_file, printable
#include "stimuli/result.h"

namespace plm {

enum class LengthUnit { automatic, metres, centimetres, inches, cmu };  // cmu: x0.056444 to metres
enum class UpAxis { y, z };

struct BvhImportOptions {
  LengthUnit units = LengthUnit::automatic;  // automatic: detect from the skeleton's height
  UpAxis up = UpAxis::y;                     // z-up files are rotated to Y up
  int first_frame = 0;                       // frames before this are dropped (e.g. CMU's added T-pose)
  int last_frame = -1;                       // inclusive, -1 = last
};

struct BvhClip {
  Clip clip;                    // metres, Y up, radians; End Sites are not joints
  double detected_scale = 1.0;  // factor applied to the file's lengths to get metres
  LengthUnit unit_used = LengthUnit::metres;
  int frames_in_file = 0;       // the file's frame count before first/last_frame
};

// Parses BVH text; `name` is used in error messages ("<name>:line N: problem").
// Position channels on non-root joints replace that joint's OFFSET (Bandai
// files). Where such a joint and all its ancestors form a single chain from
// the root (Bandai's static joint_Root -> Hips), its per-frame translation is
// carried by the root translation; elsewhere the frame-mean translation
// becomes the offset (Pose holds no per-joint translation).
Result<BvhClip> parse_bvh(std::string_view text, const std::string& name,
                          const BvhImportOptions& options = {});

// Reads the file at `path` and parses it; errors name `path`. The file must
// pass check_input_file (stimuli/input_file.h) and be at most kMaxBvhBytes long; it is read in one
// allocation of its size, so memory stays a small multiple of the file size.
Result<BvhClip> import_bvh(const std::string& path, const BvhImportOptions& options = {});

// Largest BVH file read (1 GiB): a long take at 240 Hz is tens of MB.
inline constexpr unsigned long long kMaxBvhBytes = 1ull << 30;


// Metres per file unit for a fixed unit (automatic -> 1).
double metres_per_unit(LengthUnit unit);
// "automatic", "metres", "centimetres", "inches", "cmu".
const char* to_string(LengthUnit unit);
// Parses the names above (also "m", "cm", "in"); nullopt if unknown.
std::optional<LengthUnit> parse_length_unit(std::string_view text);

}  // namespace plm
