#pragma once
// Strict reading of JSON objects for configuration files: every key must be
// known, every value of the right type; errors name the key
// ("study.json:key time_limit_s: expected a number").
#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "stimuli/result.h"

namespace plm::experiment {

// Parses a JSON file; errors: unreadable, not JSON (with the line), not an object.
Result<nlohmann::json> read_json_object_file(const std::string& path);

// Reads the members of one JSON object. Each field() call names a key and a
// setter; unknown keys are errors. `prefix` names nested objects ("camera.").
class JsonFields {
 public:
  JsonFields(const nlohmann::json& object, std::string file, std::string prefix = "");

  void number(const std::string& key, double& out, double lo, double hi);
  void integer(const std::string& key, int& out, int lo, int hi);
  void integer64(const std::string& key, std::optional<long long>& out);
  void string(const std::string& key, std::string& out);
  void rgb(const std::string& key, std::array<float, 3>& out);
  // A nested object read by `read` (which gets its own JsonFields).
  void object(const std::string& key, const std::function<void(JsonFields&)>& read);

  // The first error: a bad value or, after all fields, an unknown key.
  std::optional<InputError> finish();
  void fail(const std::string& key, const std::string& message);
  const std::string& file() const { return file_; }
  std::string where(const std::string& key) const { return "key " + prefix_ + key; }

 private:
  const nlohmann::json* find(const std::string& key);
  const nlohmann::json& j_;
  std::string file_, prefix_;
  std::map<std::string, bool> seen_;
  std::optional<InputError> error_;
};

}  // namespace plm::experiment
