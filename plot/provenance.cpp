#include "plot/provenance.h"

#include <unistd.h>

#include <ctime>
#include <fstream>

#include "plm/version.h"
#include "plot/html.h"
#include "stimuli/sha256.h"

namespace plm::plot {
namespace {

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::string host_name() {
  char b[256] = {};
  if (gethostname(b, sizeof b - 1) != 0) return "unknown";
  return b;
}

std::string file_sha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  Sha256 h;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) h.update(buf, static_cast<size_t>(in.gcount()));
  return h.hex_digest();
}

// Quotes an argument for a POSIX shell when it holds anything but safe characters.
std::string quote(const std::string& a) {
  const bool safe = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                      "0123456789-_./=,:+@%") == std::string::npos;
  if (safe) return a;
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string shell_line(int argc, const char* const* argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + quote(argv[i]);
  return s;
}

Provenance make_provenance(const std::string& tool, int argc, const char* const* argv) {
  Provenance p;
  p.tool = tool;
  p.version = kVersion;
  p.git_revision = kGitRevision;
  p.command_line = shell_line(argc, argv);
  p.time_utc = utc_now();
  p.host = host_name();
  return p;
}

void add_input(Provenance& p, const std::string& path) { p.inputs.push_back({path, file_sha256(path)}); }

nlohmann::json to_json(const Provenance& p) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const InputFile& f : p.inputs) inputs.push_back({{"path", f.path}, {"sha256", f.sha256}});
  return {{"tool", p.tool},       {"version", p.version},   {"git_revision", p.git_revision},
          {"command_line", p.command_line}, {"time_utc", p.time_utc}, {"host", p.host},
          {"inputs", inputs},     {"seeds", p.seeds}};
}

std::string provenance_html(const Provenance& p) {
  std::string h = "<section id=\"provenance\"><h2>Provenance</h2><table class=\"kv\">";
  auto row = [&](const std::string& k, const std::string& v) {
    h += "<tr><td>" + k + "</td><td>" + v + "</td></tr>";
  };
  row("tool", html_escape(p.tool + " " + p.version));
  row("git revision", "<code class=\"git-revision\">" + html_escape(p.git_revision) + "</code>");
  row("command line", "<code class=\"command-line\">" + html_escape(p.command_line) + "</code>");
  row("run at (UTC)", html_escape(p.time_utc));
  row("host", html_escape(p.host));
  std::string seeds;
  for (const auto& [k, v] : p.seeds.items()) seeds += (seeds.empty() ? "" : ", ") + html_escape(k) + " " + html_escape(v.dump());
  row("seeds", seeds.empty() ? "none" : seeds);
  std::string in = std::to_string(p.inputs.size()) + " file(s)";
  for (size_t i = 0; i < p.inputs.size() && i < 40; ++i)
    in += "<br><code>" + html_escape(p.inputs[i].sha256.substr(0, 16)) + "</code> " + html_escape(p.inputs[i].path);
  if (p.inputs.size() > 40) in += "<br>&hellip; (all with full SHA-256 in the JSON outputs)";
  row("inputs (SHA-256)", in);
  return h + "</table></section>\n";
}

}  // namespace plm::plot
