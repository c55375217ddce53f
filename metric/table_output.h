#pragma once
// The fitted table as text (terminal), Markdown, CSV and JSON.
#include <nlohmann/json.hpp>
#include <string>

#include "metric/fit_table.h"

namespace plm {

std::string table_text(const FitTable& t);      // aligned columns, for the terminal
std::string table_markdown(const FitTable& t);  // one row per cell; all-three cells list a/p/v weights
std::string table_csv(const FitTable& t);       // header + one row per cell, weight_<component>_<group>
nlohmann::json table_json(const FitTable& t);

}  // namespace plm
