#pragma once
// The command-line convention of the four tools, for their main.cpp files
// (header-only: the libraries never see CLI11). Whole numbers are plain
// decimal digits (CLI11 alone reads "010" as octal, "0x10" as hex and "-1"
// into an unsigned as 2^64 - 1); a mistyped option or command is named with
// the closest valid one.
#include <algorithm>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stimuli/command_line.h"

namespace plm::cli {

// Plain decimal numbers in [lo, hi]; hands CLI11 the number without leading
// zeros, so use it with transform().
inline CLI::Validator whole_number(unsigned long long lo, unsigned long long hi) {
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& in) -> std::string {
        const auto v = parse_whole_number(in, lo, hi);
        if (!v) return "'" + in + "' is not a whole number from " + range;
        in = std::to_string(*v);
        return "";
      },
      "in " + range);
}

// The one line for a usage error: "unknown option '--seeed' (did you mean
// '--seed'?)", "unknown command 'tabel' (did you mean 'table'?)", else CLI11's.
inline std::string usage_line(const CLI::App& app, const CLI::ParseError& e, const std::vector<std::string>& args) {
  if (!dynamic_cast<const CLI::ExtrasError*>(&e)) return e.what();
  std::vector<std::string> options, commands;
  for (const CLI::Option* opt : app.get_options())
    for (const auto& n : opt->get_lnames()) options.push_back("--" + n);
  for (const CLI::App* sub : app.get_subcommands({})) {
    commands.push_back(sub->get_name());
    for (const CLI::Option* opt : sub->get_options())
      for (const auto& n : opt->get_lnames()) options.push_back("--" + n);
  }
  for (const auto& a : args) {
    const std::string name = a.substr(0, a.find('='));
    if (a.rfind("--", 0) == 0 && std::find(options.begin(), options.end(), name) == options.end()) {
      const std::string best = closest_name(name, options);
      return "unknown option '" + a + "'" + (best.empty() ? "" : " (did you mean '" + best + "'?)");
    }
  }
  if (!commands.empty()) {
    // The first word CLI11 could not place, when it is no path, is a mistyped command.
    const std::vector<std::string> extra = app.remaining();
    if (!extra.empty() && extra[0].rfind('-', 0) != 0 && extra[0].find_first_of("/.") == std::string::npos) {
      const std::string best = closest_name(extra[0], commands);
      std::string list;
      for (const auto& c : commands) list += (list.empty() ? "" : ", ") + c;
      return "unknown command '" + extra[0] + "'" +
             (best.empty() ? " (commands: " + list + ")" : " (did you mean '" + best + "'?)");
    }
  }
  return e.what();
}

}  // namespace plm::cli
