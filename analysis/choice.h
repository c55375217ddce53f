#pragma once
// One answered trial as the maths sees it: who answered, the four walkers on
// screen (indices into the study's walker list) and the chosen pair.
#include <array>

namespace plm::analysis {

struct Choice {
  int participant = 0;            // index into the study's participant list
  std::array<int, 4> shown{};     // walker indices, by screen position
  int chosen_a = 0, chosen_b = 0; // walker indices of the chosen pair (both in `shown`)
};

}  // namespace plm::analysis
