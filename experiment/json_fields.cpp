#include "experiment/json_fields.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace plm::experiment {
namespace {
std::string short_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}
}  // namespace

Result<nlohmann::json> read_json_object_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InputError{path, "", "cannot read file"};
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Turn the byte offset into a line number, which is what editors show.
    size_t pos = std::min<size_t>(e.byte, text.size());
    int line = 1;
    for (size_t i = 0; i + 1 < pos; ++i) line += text[i] == '\n';
    return InputError{path, "line " + std::to_string(line), "not valid JSON"};
  }
  if (!j.is_object()) return InputError{path, "", "expected a JSON object"};
  return j;
}

JsonFields::JsonFields(const nlohmann::json& object, std::string file, std::string prefix)
    : j_(object), file_(std::move(file)), prefix_(std::move(prefix)) {
  for (auto it = j_.begin(); it != j_.end(); ++it) seen_[it.key()] = false;
}

const nlohmann::json* JsonFields::find(const std::string& key) {
  if (error_) return nullptr;
  auto it = j_.find(key);
  if (it == j_.end()) return nullptr;
  seen_[key] = true;
  return &*it;
}

void JsonFields::fail(const std::string& key, const std::string& message) {
  if (!error_) error_ = InputError{file_, where(key), message};
}

void JsonFields::number(const std::string& key, double& out, double lo, double hi) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_number()) return fail(key, "expected a number");
  double x = v->get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    return fail(key, "expected a number in [" + short_number(lo) + ", " + short_number(hi) + "]");
  out = x;
}

void JsonFields::integer(const std::string& key, int& out, int lo, int hi) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_number_integer()) return fail(key, "expected an integer");
  long long x = v->get<long long>();
  if (x < lo || x > hi)
    return fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  out = int(x);
}

void JsonFields::integer64(const std::string& key, std::optional<long long>& out) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (v->is_null()) {
    out.reset();
    return;
  }
  if (!v->is_number_integer()) return fail(key, "expected an integer or null");
  if (v->is_number_unsigned() && v->get<unsigned long long>() > 9223372036854775807ULL)
    return fail(key, "expected an integer below 2^63");
  out = v->get<long long>();
}

void JsonFields::string(const std::string& key, std::string& out) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_string()) return fail(key, "expected a string");
  out = v->get<std::string>();
}

void JsonFields::rgb(const std::string& key, std::array<float, 3>& out) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  bool ok = v->is_array() && v->size() == 3;
  for (size_t i = 0; ok && i < 3; ++i)
    ok = (*v)[i].is_number() && (*v)[i].get<double>() >= 0 && (*v)[i].get<double>() <= 1;
  if (!ok) return fail(key, "expected [r, g, b] with values in [0, 1]");
  for (size_t i = 0; i < 3; ++i) out[i] = (*v)[i].get<float>();
}

void JsonFields::object(const std::string& key, const std::function<void(JsonFields&)>& read) {
  const nlohmann::json* v = find(key);
  if (!v) return;
  if (!v->is_object()) return fail(key, "expected an object");
  JsonFields inner(*v, file_, prefix_ + key + ".");
  read(inner);
  if (auto e = inner.finish()) error_ = *e;
}

std::optional<InputError> JsonFields::finish() {
  if (error_) return error_;
  for (const auto& [k, used] : seen_)
    if (!used) return InputError{file_, where(k), "unknown key"};
  return std::nullopt;
}

}  // namespace plm::experiment
