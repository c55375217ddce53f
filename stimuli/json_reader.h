#pragma once
// The one strict JSON reader of plm: every JSON input (study and observer
// configurations, manifests, stimulus sets, metric files, difference matrices)
// is parsed and checked through it, so every error is the same one line
// "file:key walkers[3].label: expected a string" and no nlohmann exception
// reaches a caller.
//
//   auto j = read_json_file(path, "manifest");      // parse: line and column on error
//   if (!j) return j.error();
//   JsonObjectReader r(*j, path);                     // unknown keys are errors
//   r.string("name", m.name);
//   r.number("time_limit_s", c.time_limit_s, 0.1, 86400);
//   r.array("walkers", [&](JsonObjectReader& w, const std::string& key) {...});
//   if (auto e = r.finish()) return *e;
#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stimuli/result.h"

namespace plm {

// Reads and parses a JSON file. `what` names the file kind in messages
// ("cannot open manifest"). Errors: missing, a directory or other non-regular
// file, unreadable, larger than `max_bytes`, not JSON (with line and column).
// A UTF-8 byte-order mark is accepted. The ordered variant keeps key order
// (metric files index weights by the order of their groups).
Result<nlohmann::json> read_json_file(const std::string& path, const std::string& what = "JSON file",
                                      size_t max_bytes = size_t(1) << 31);
Result<nlohmann::ordered_json> read_ordered_json_file(const std::string& path,
                                                      const std::string& what = "JSON file",
                                                      size_t max_bytes = size_t(1) << 31);
// Parses JSON text held in memory (e.g. a configuration stored in a database).
Result<nlohmann::json> parse_json_text(const std::string& text, const std::string& file);

// Whether keys a reader did not ask for are errors (configuration files a
// person writes: a typo must not be ignored) or allowed (files other tools
// write, which carry more than this reader needs).
enum class UnknownKeys { error, allowed };

// Reads the members of one JSON object. Each call names a key and where the
// value goes; an absent key leaves the destination as it is unless it is
// required. The first error sticks; finish() reports it, or else the first
// unknown key. `prefix` names nested objects ("camera.", "walkers[2].").
template <class Json>
class BasicJsonObjectReader {
 public:
  BasicJsonObjectReader(const Json& object, std::string file, std::string prefix = "",
                        UnknownKeys unknown = UnknownKeys::error);

  // Marks `key` as required: absent gives "missing".
  BasicJsonObjectReader& required(const std::string& key);
  bool has(const std::string& key) const;

  void number(const std::string& key, double& out, double lo, double hi);
  void integer(const std::string& key, int& out, int lo, int hi);
  void integer64(const std::string& key, std::optional<long long>& out);  // null resets
  void boolean(const std::string& key, bool& out);
  void string(const std::string& key, std::string& out);
  void nonempty_string(const std::string& key, std::string& out);
  void strings(const std::string& key, std::vector<std::string>& out);
  void numbers(const std::string& key, std::vector<double>& out);  // finite numbers
  void rgb(const std::string& key, std::array<float, 3>& out);      // each in [0, 1]
  // A nested object read by `read` with its own reader (same unknown-key rule).
  void object(const std::string& key, const std::function<void(BasicJsonObjectReader&)>& read);
  // An array of objects; `read` gets each element's reader and its key path.
  void objects(const std::string& key,
               const std::function<void(BasicJsonObjectReader&, const std::string& key)>& read);
  // The raw value for a structure the typed calls do not cover (nullptr when
  // absent or after an error); the key counts as read.
  const Json* value(const std::string& key);
  // Accepts a key without reading it (e.g. a hash checked elsewhere).
  void ignore(const std::string& key);

  void fail(const std::string& key, const std::string& message);
  bool failed() const { return error_.has_value(); }
  // The first error: a bad value, a missing required key or an unknown key.
  std::optional<InputError> finish();

  const std::string& file() const { return file_; }
  std::string where(const std::string& key) const { return "key " + prefix_ + key; }
  std::string path(const std::string& key) const { return prefix_ + key; }

 private:
  const Json* find(const std::string& key);
  const Json& j_;
  std::string file_, prefix_;
  UnknownKeys unknown_;
  std::map<std::string, bool> seen_;
  std::vector<std::string> required_;
  std::optional<InputError> error_;
};

using JsonObjectReader = BasicJsonObjectReader<nlohmann::json>;
using OrderedJsonObjectReader = BasicJsonObjectReader<nlohmann::ordered_json>;

// A short, printable description of a JSON value for messages: numbers and
// booleans as written ("6.5", "true"), "the string \"10\"", "an array", "null".
template <class Json>
std::string json_type_name(const Json& v);

}  // namespace plm
