#pragma once
// Where an output came from: the tool, its version and the git revision it was
// built from, the full command line, when (UTC) and where (host) it ran, every
// input with its SHA-256, and the seeds. Every report and JSON output of every
// tool records one, so a figure in a paper can be traced back and rerun.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace plm::plot {

struct InputFile {
  std::string path;    // as the user gave it
  std::string sha256;  // lower-case hex; "" when the file could not be read
};

struct Provenance {
  std::string tool;          // "plm-analyze"
  std::string version;       // plm::kVersion
  std::string git_revision;  // plm::kGitRevision: "1a2b3c4d5e6f", "...-dirty" or "unknown"
  std::string command_line;  // the arguments, shell-quoted where needed
  std::string time_utc;      // ISO 8601, "2026-12-16T05:22:34Z"
  std::string host;
  std::vector<InputFile> inputs;
  nlohmann::json seeds = nlohmann::json::object();  // name -> seed
};

// Provenance of this run of `tool` (now, this host, this build).
Provenance make_provenance(const std::string& tool, int argc, const char* const* argv);

// Records an input file and its SHA-256 (read now).
void add_input(Provenance& p, const std::string& path);

// The arguments as one line a shell reads back to the same arguments.
std::string shell_line(int argc, const char* const* argv);

// {"tool", "version", "git_revision", "command_line", "time_utc", "host",
//  "inputs": [{"path", "sha256"}], "seeds": {...}}
nlohmann::json to_json(const Provenance& p);

// An HTML <section id="provenance"> with the same facts (at most 40 inputs
// listed; the JSON outputs list all).
std::string provenance_html(const Provenance& p);

}  // namespace plm::plot
