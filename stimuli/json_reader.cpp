#include "stimuli/json_reader.h"

#include <simdjson.h>

#include <cmath>
#include <cstdio>

#include "stimuli/input_file.h"

static_assert(plm::kInputPadding >= simdjson::SIMDJSON_PADDING, "read_input_file pads for simdjson");

namespace plm {

namespace {

std::string short_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// "line 3, column 7" of a byte offset (1-based, as editors show it).
std::string text_place(const std::string& text, size_t byte) {
  const size_t pos = std::min(byte, text.size());
  int line = 1, column = 1;
  for (size_t i = 0; i + 1 < pos; ++i) {
    if (text[i] == '\n') ++line, column = 1;
    else ++column;
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// nlohmann's explanation without its "[json.exception...] parse error at ..." prefix.
std::string parse_reason(const nlohmann::json::parse_error& e) {
  std::string what = e.what();
  const size_t colon = what.find(": ");
  if (colon != std::string::npos) what = what.substr(colon + 2);
  return printable(what.substr(0, 160));
}

// Documents from this size on (stimulus sets: megabytes of base64 frame
// blocks) are parsed by simdjson, which scans strings with SIMD; nlohmann's
// lexer appends a character at a time, which was half of plm-experiment's
// start-up on a set file. The value built is the one nlohmann's parser builds
// (numbers >= 0 unsigned, a repeated key keeps its last value). Anything
// simdjson refuses is parsed again by nlohmann, whose message names the line
// and column (and which accepts integers beyond 64 bits as doubles).
constexpr size_t kFastParseBytes = size_t(1) << 18;

template <class Json>
bool from_simdjson(simdjson::dom::element e, Json& out) {
  using simdjson::dom::element_type;
  switch (e.type()) {
    case element_type::ARRAY: {
      simdjson::dom::array items;
      if (e.get_array().get(items) != simdjson::SUCCESS) return false;
      out = Json::array();
      for (simdjson::dom::element x : items) {
        out.push_back(Json());
        if (!from_simdjson(x, out.back())) return false;
      }
      return true;
    }
    case element_type::OBJECT: {
      simdjson::dom::object members;
      if (e.get_object().get(members) != simdjson::SUCCESS) return false;
      out = Json::object();
      for (simdjson::dom::key_value_pair kv : members)
        if (!from_simdjson(kv.value, out[std::string(kv.key)])) return false;
      return true;
    }
    case element_type::INT64: {
      const int64_t v = e.get_int64().value_unsafe();
      if (v >= 0) out = static_cast<uint64_t>(v);
      else out = v;
      return true;
    }
    case element_type::UINT64: out = e.get_uint64().value_unsafe(); return true;
    case element_type::DOUBLE: out = e.get_double().value_unsafe(); return true;
    case element_type::STRING: out = std::string(e.get_string().value_unsafe()); return true;
    case element_type::BOOL: out = e.get_bool().value_unsafe(); return true;
    case element_type::NULL_VALUE: out = nullptr; return true;
  }
  return false;
}

// simdjson's parse of `text`, in place when it has simdjson's padding
// allocated past its end (read_input_file's strings do; else one copy).
// `text` is released once simdjson has it (its strings are then in the
// parser's buffer), so the values built reuse its memory: a set file's text
// is 600 pages that need not be touched twice. nullopt (text kept) when
// simdjson refuses it.
template <class Json>
std::optional<Json> parse_fast(std::string& text) {
  simdjson::dom::parser parser;
  simdjson::dom::element root;
  const bool copy = text.capacity() < text.size() + simdjson::SIMDJSON_PADDING;
  if (parser.parse(text.data(), text.size(), copy).get(root) != simdjson::SUCCESS) return std::nullopt;
  std::string().swap(text);
  Json out;
  if (!from_simdjson(root, out)) return std::nullopt;
  return out;
}

template <class Json>
Result<Json> parse_with_nlohmann(const std::string& text, const std::string& file) {
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return InputError{file, text_place(text, e.byte), "not valid JSON: " + parse_reason(e)};
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for any type
    return InputError{file, "", "not valid JSON: " + printable(e.what())};
  }
}

template <class Json>
Result<Json> parse_text(std::string&& text, const std::string& file) {
  if (text.size() >= kFastParseBytes) {
    if (std::optional<Json> fast = parse_fast<Json>(text)) return std::move(*fast);
    if (text.empty()) return InputError{file, "", "not valid JSON"};  // released, then refused: not expected
  }
  return parse_with_nlohmann<Json>(text, file);
}

template <class Json>
Result<Json> parse_text(const std::string& text, const std::string& file) {
  if (text.size() >= kFastParseBytes) return parse_text<Json>(std::string(text), file);
  return parse_with_nlohmann<Json>(text, file);
}

template <class Json>
Result<Json> read_file(const std::string& path, const std::string& what, size_t max_bytes) {
  auto text = read_input_file(path, what, max_bytes);
  if (!text) return text.error();
  return parse_text<Json>(std::move(*text), path);
}

}  // namespace

Result<nlohmann::json> read_json_file(const std::string& path, const std::string& what, size_t max_bytes) {
  return read_file<nlohmann::json>(path, what, max_bytes);
}

Result<nlohmann::ordered_json> read_ordered_json_file(const std::string& path, const std::string& what,
                                                      size_t max_bytes) {
  return read_file<nlohmann::ordered_json>(path, what, max_bytes);
}

Result<nlohmann::json> parse_json_text(const std::string& text, const std::string& file) {
  return parse_text<nlohmann::json>(text, file);
}

template <class Json>
std::string json_type_name(const Json& v) {
  if (v.is_null()) return "null";
  // Numbers and booleans are short: show them (6.5 where an integer belongs).
  if (v.is_number() || v.is_boolean()) return printable(v.dump().substr(0, 24));
  if (v.is_string()) {
    const std::string& s = v.template get_ref<const typename Json::string_t&>();
    return "the string \"" + printable(s.substr(0, 24)) + (s.size() > 24 ? "...\"" : "\"");
  }
  if (v.is_array()) return "an array";
  return "an object";
}

template <class Json>
BasicJsonObjectReader<Json>::BasicJsonObjectReader(const Json& object, std::string file, std::string prefix,
                                                   UnknownKeys unknown)
    : j_(object), file_(std::move(file)), prefix_(std::move(prefix)), unknown_(unknown) {
  if (!j_.is_object()) {
    const std::string key = prefix_.empty() ? "" : prefix_.substr(0, prefix_.size() - 1);
    error_ = InputError{file_, key.empty() ? "" : "key " + key, "expected a JSON object, found " + json_type_name(j_)};
    return;
  }
  for (auto it = j_.begin(); it != j_.end(); ++it) seen_[it.key()] = false;
}

template <class Json>
BasicJsonObjectReader<Json>& BasicJsonObjectReader<Json>::required(const std::string& key) {
  required_.push_back(key);
  return *this;
}

template <class Json>
bool BasicJsonObjectReader<Json>::has(const std::string& key) const {
  return j_.is_object() && j_.contains(key);
}

template <class Json>
const Json* BasicJsonObjectReader<Json>::find(const std::string& key) {
  if (error_) return nullptr;
  auto it = j_.find(key);
  if (it == j_.end()) return nullptr;
  seen_[key] = true;
  return &*it;
}

template <class Json>
void BasicJsonObjectReader<Json>::fail(const std::string& key, const std::string& message) {
  if (!error_) error_ = InputError{file_, where(key), message};
}

template <class Json>
void BasicJsonObjectReader<Json>::number(const std::string& key, double& out, double lo, double hi) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_number()) return fail(key, "expected a number, found " + json_type_name(*v));
  const double x = v->template get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    return fail(key, "expected a number in [" + short_number(lo) + ", " + short_number(hi) + "]");
  out = x;
}

template <class Json>
void BasicJsonObjectReader<Json>::integer(const std::string& key, int& out, int lo, int hi) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_number_integer()) return fail(key, "expected an integer, found " + json_type_name(*v));
  // Unsigned values above 2^63 would wrap in get<long long>().
  const bool huge = v->is_number_unsigned() && v->template get<unsigned long long>() > (1ULL << 62);
  const long long x = huge ? (1LL << 62) : v->template get<long long>();
  if (x < lo || x > hi)
    return fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  out = int(x);
}

template <class Json>
void BasicJsonObjectReader<Json>::integer64(const std::string& key, std::optional<long long>& out) {
  const Json* v = find(key);
  if (!v) return;
  if (v->is_null()) return out.reset();
  if (!v->is_number_integer()) return fail(key, "expected an integer or null, found " + json_type_name(*v));
  if (v->is_number_unsigned() && v->template get<unsigned long long>() > 9223372036854775807ULL)
    return fail(key, "expected an integer below 2^63");
  out = v->template get<long long>();
}

template <class Json>
void BasicJsonObjectReader<Json>::boolean(const std::string& key, bool& out) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_boolean()) return fail(key, "expected true or false, found " + json_type_name(*v));
  out = v->template get<bool>();
}

template <class Json>
void BasicJsonObjectReader<Json>::string(const std::string& key, std::string& out) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_string()) return fail(key, "expected a string, found " + json_type_name(*v));
  out = v->template get<std::string>();
}

template <class Json>
void BasicJsonObjectReader<Json>::nonempty_string(const std::string& key, std::string& out) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_string() || v->template get<std::string>().empty())
    return fail(key, "expected a non-empty string, found " + (v->is_string() ? std::string("\"\"") : json_type_name(*v)));
  out = v->template get<std::string>();
}

template <class Json>
void BasicJsonObjectReader<Json>::strings(const std::string& key, std::vector<std::string>& out) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_array()) return fail(key, "expected an array of strings, found " + json_type_name(*v));
  std::vector<std::string> s;
  for (size_t i = 0; i < v->size(); ++i) {
    if (!(*v)[i].is_string())
      return fail(key + "[" + std::to_string(i) + "]", "expected a string, found " + json_type_name((*v)[i]));
    s.push_back((*v)[i].template get<std::string>());
  }
  out = std::move(s);
}

template <class Json>
void BasicJsonObjectReader<Json>::numbers(const std::string& key, std::vector<double>& out) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_array()) return fail(key, "expected an array of numbers, found " + json_type_name(*v));
  std::vector<double> x;
  for (size_t i = 0; i < v->size(); ++i) {
    const Json& e = (*v)[i];
    if (!e.is_number() || !std::isfinite(e.template get<double>()))
      return fail(key + "[" + std::to_string(i) + "]", "expected a finite number, found " + json_type_name(e));
    x.push_back(e.template get<double>());
  }
  out = std::move(x);
}

template <class Json>
void BasicJsonObjectReader<Json>::rgb(const std::string& key, std::array<float, 3>& out) {
  const Json* v = find(key);
  if (!v) return;
  bool ok = v->is_array() && v->size() == 3;
  for (size_t i = 0; ok && i < 3; ++i)
    ok = (*v)[i].is_number() && (*v)[i].template get<double>() >= 0 && (*v)[i].template get<double>() <= 1;
  if (!ok) return fail(key, "expected [r, g, b] with values in [0, 1]");
  for (size_t i = 0; i < 3; ++i) out[i] = (*v)[i].template get<float>();
}

template <class Json>
void BasicJsonObjectReader<Json>::object(const std::string& key,
                                         const std::function<void(BasicJsonObjectReader&)>& read) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_object()) return fail(key, "expected an object, found " + json_type_name(*v));
  BasicJsonObjectReader inner(*v, file_, prefix_ + key + ".", unknown_);
  read(inner);
  if (auto e = inner.finish()) error_ = *e;
}

template <class Json>
void BasicJsonObjectReader<Json>::objects(
    const std::string& key, const std::function<void(BasicJsonObjectReader&, const std::string&)>& read) {
  const Json* v = find(key);
  if (!v) return;
  if (!v->is_array()) return fail(key, "expected an array of objects, found " + json_type_name(*v));
  for (size_t i = 0; i < v->size() && !error_; ++i) {
    const std::string at = key + "[" + std::to_string(i) + "]";
    BasicJsonObjectReader inner((*v)[i], file_, prefix_ + at + ".", unknown_);
    read(inner, prefix_ + at);
    if (auto e = inner.finish()) error_ = *e;
  }
}

template <class Json>
const Json* BasicJsonObjectReader<Json>::value(const std::string& key) {
  return find(key);
}

template <class Json>
void BasicJsonObjectReader<Json>::ignore(const std::string& key) {
  find(key);
}

template <class Json>
std::optional<InputError> BasicJsonObjectReader<Json>::finish() {
  if (error_) return error_;
  for (const std::string& key : required_)
    if (!j_.contains(key)) return InputError{file_, where(key), "missing"};
  if (unknown_ == UnknownKeys::error)
    for (const auto& [k, used] : seen_)
      if (!used) return InputError{file_, where(printable(k.substr(0, 80))), "unknown key"};
  return std::nullopt;
}

template class BasicJsonObjectReader<nlohmann::json>;
template class BasicJsonObjectReader<nlohmann::ordered_json>;
template std::string json_type_name(const nlohmann::json&);
template std::string json_type_name(const nlohmann::ordered_json&);

}  // namespace plm
