#pragma once
// The perceptual difference matrix a fit reads: matrix.json as plm-analyze
// writes it (docs/definitions.md): "walkers", "difference" (null = pair never shown),
// optionally "reliability" with the split-half noise ceiling.
#include <optional>
#include <string>
#include <vector>

#include "stimuli/result.h"

namespace plm {

struct PerceptualMatrix {
  std::vector<std::string> walkers;                        // #W ids
  std::vector<std::vector<std::optional<double>>> difference;  // #W by #W, symmetric, nullopt = missing
  std::optional<double> noise_ceiling;  // split-half reliability (Spearman–Brown), when present
};

// Validates: object, unique string ids, square #W×#W, numbers finite in
// [0, 1] or null, symmetric, zero diagonal. Errors name the file and key.
Result<PerceptualMatrix> load_perceptual_matrix(const std::string& path);

}  // namespace plm
