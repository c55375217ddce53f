#pragma once
// Agreement figures between model and perceived differences.
#include <vector>

namespace plm {

double pearson(const std::vector<double>& x, const std::vector<double>& y);   // NaN if a side is constant
double spearman(const std::vector<double>& x, const std::vector<double>& y);  // Pearson of average ranks
std::vector<double> average_ranks(const std::vector<double>& x);              // ties share their mean rank (1-based)

}  // namespace plm
