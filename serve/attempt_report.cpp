#include "serve/attempt_report.h"

#include <array>

#include "stimuli/json_reader.h"

namespace plm::serve {
namespace {

constexpr double kMaxMs = 1e12;  // page clocks start at 0 with the page; a day is ~8.6e7 ms
constexpr size_t kMaxFrames = 4000, kMaxClicks = 32;

bool is_attempt_id(const std::string& s) {
  if (s.size() < 8 || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

// The index of the click that selects the second walker (the answer), or -1
// when the clicks never do. A click on a selected walker deselects it, as in the lab.
int answering_click(const std::vector<ClickReport>& clicks) {
  std::array<bool, 4> selected{};
  int count = 0;
  for (size_t i = 0; i < clicks.size(); ++i) {
    bool& s = selected[size_t(clicks[i].position)];
    s = !s;
    count += s ? 1 : -1;
    if (count == 2) return int(i);
  }
  return -1;
}

void read_click(JsonObjectReader& r, ClickReport& c) {
  r.required("position").required("t_ms");
  r.integer("position", c.position, 0, 3);
  r.number("t_ms", c.t_ms, 0, kMaxMs);
  std::string input = "mouse";
  r.string("input", input);
  if (input == "keyboard") c.input = experiment::InputMethod::keyboard;
  else if (input != "mouse") r.fail("input", "expected \"mouse\" or \"keyboard\"");
}

std::optional<std::string> sequence_problem(const AttemptReport& a) {
  double last = a.onset_ms;
  for (double f : a.frames_ms) {
    if (f < last) return "frames_ms: expected increasing times from onset_ms";
    last = f;
  }
  last = a.onset_ms;
  for (const auto& c : a.clicks) {
    if (c.t_ms < last) return "clicks: expected times in order, none before onset_ms";
    last = c.t_ms;
  }
  const int answer = answering_click(a.clicks);
  if (answer >= 0 && a.timeout) return "timeout: the clicks answer the trial";
  if (answer < 0 && !a.timeout) return "clicks: they do not select two walkers (and no timeout)";
  if (answer >= 0 && size_t(answer) + 1 != a.clicks.size()) return "clicks: clicks after the answer";
  return std::nullopt;
}

}  // namespace

Result<AttemptReport> parse_attempt_report(const nlohmann::json& body) {
  const std::string file = "request";
  if (!body.is_object()) return InputError{file, "", "expected a JSON object"};
  AttemptReport a;
  JsonObjectReader r(body, file);
  r.required("attempt_id").required("trial").required("attempt").required("slot").required("onset_ms");
  r.string("attempt_id", a.attempt_id);
  if (!r.failed() && !is_attempt_id(a.attempt_id)) r.fail("attempt_id", "expected 8-64 letters, digits, _ or -");
  r.boolean("practice", a.practice);
  r.integer("trial", a.trial, 1, 100000);
  r.integer("attempt", a.attempt, 1, 1000000);
  r.integer("slot", a.slot, 0, 10000000);
  r.number("onset_ms", a.onset_ms, 0, kMaxMs);
  r.numbers("frames_ms", a.frames_ms);
  if (a.frames_ms.size() > kMaxFrames) r.fail("frames_ms", "more than 4000 frames");
  r.objects("clicks", [&](JsonObjectReader& c, const std::string&) {
    if (a.clicks.size() >= kMaxClicks) return c.fail("position", "more than 32 clicks");
    read_click(c, a.clicks.emplace_back());
  });
  r.boolean("timeout", a.timeout);
  if (auto e = r.finish()) return *e;
  if (auto p = sequence_problem(a)) return InputError{file, "", *p};
  return a;
}

}  // namespace plm::serve
