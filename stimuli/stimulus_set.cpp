#include "stimuli/stimulus_set.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stimuli/mannequin.h"
#include "stimuli/procedural_walker.h"
#include "stimuli/sha256.h"

namespace plm {

using nlohmann::json;

const Walker* StimulusSet::find(const std::string& id) const {
  for (const Walker& w : walkers)
    if (w.id == id) return &w;
  return nullptr;
}

std::vector<std::string> StimulusSet::ids() const {
  std::vector<std::string> out;
  for (const Walker& w : walkers) out.push_back(w.id);
  return out;
}

namespace {

void hash_double(Sha256& h, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  uint8_t b[8];
  for (int i = 0; i < 8; ++i) b[i] = uint8_t(bits >> (8 * i));
  h.update(b, 8);
}

void hash_string(Sha256& h, const std::string& s) {
  hash_double(h, static_cast<double>(s.size()));
  h.update(s);
}

json vec_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json frame_json(const Pose& p) {
  json a = json::array({p.root_translation.x(), p.root_translation.y(), p.root_translation.z()});
  for (const Quat& q : p.local_rotations) {
    a.push_back(q.w()); a.push_back(q.x()); a.push_back(q.y()); a.push_back(q.z());
  }
  return a;
}

// Reading: every failure names the JSON key path.
struct Reader {
  std::string file;
  InputError fail(const std::string& key, const std::string& msg) const { return {file, "key " + key, msg}; }
};

bool finite_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

// An optional string key: absent leaves `out` as it is; any other type is an
// error (json::value would throw a type_error that nothing upstream expects).
bool optional_string(const json& obj, const char* key, std::string& out) {
  if (!obj.contains(key)) return true;
  if (!obj[key].is_string()) return false;
  out = obj[key].get<std::string>();
  return true;
}

Result<Vec3> read_vec3(const Reader& r, const json& v, const std::string& key) {
  if (!v.is_array() || v.size() != 3 || !finite_number(v[0]) || !finite_number(v[1]) || !finite_number(v[2]))
    return r.fail(key, "expected an array of 3 finite numbers");
  return Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
}

Result<Skeleton> read_skeleton(const Reader& r, const json& j) {
  if (!j.is_object()) return r.fail("skeleton", "expected an object");
  for (const char* k : {"names", "parents", "offsets", "end_offsets"})
    if (!j.contains(k) || !j[k].is_array()) return r.fail(std::string("skeleton.") + k, "expected an array");
  Skeleton s;
  const size_t n = j["names"].size();
  for (const char* k : {"parents", "offsets", "end_offsets"})
    if (j[k].size() != n) return r.fail(std::string("skeleton.") + k, "length differs from skeleton.names");
  for (size_t i = 0; i < n; ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    if (!j["names"][i].is_string()) return r.fail("skeleton.names" + at, "expected a string");
    if (!j["parents"][i].is_number_integer()) return r.fail("skeleton.parents" + at, "expected an integer");
    s.names.push_back(j["names"][i].get<std::string>());
    s.parents.push_back(j["parents"][i].get<int>());
    auto o = read_vec3(r, j["offsets"][i], "skeleton.offsets" + at);
    if (!o) return o.error();
    auto e = read_vec3(r, j["end_offsets"][i], "skeleton.end_offsets" + at);
    if (!e) return e.error();
    s.offsets.push_back(*o);
    s.end_offsets.push_back(*e);
  }
  if (auto msg = s.validate(); !msg.empty()) return r.fail("skeleton", msg);
  return s;
}

Result<Pose> read_frame(const Reader& r, const json& f, int joints, const std::string& key) {
  const size_t want = 3 + 4 * static_cast<size_t>(joints);
  if (!f.is_array() || f.size() != want)
    return r.fail(key, "expected " + std::to_string(want) + " numbers (3 + 4 per joint)");
  std::vector<double> v(want);
  for (size_t i = 0; i < want; ++i) {
    if (!finite_number(f[i])) return r.fail(key + "[" + std::to_string(i) + "]", "expected a finite number");
    v[i] = f[i].get<double>();
  }
  Pose p;
  p.root_translation = Vec3(v[0], v[1], v[2]);
  for (int j = 0; j < joints; ++j) {
    Quat q(v[3 + 4 * j], v[4 + 4 * j], v[5 + 4 * j], v[6 + 4 * j]);
    if (std::abs(q.norm() - 1.0) > 1e-6) return r.fail(key, "rotation of joint " + std::to_string(j) + " is not a unit quaternion");
    p.local_rotations.push_back(q);
  }
  return p;
}

Result<Walker> read_walker(const Reader& r, const json& w, const Skeleton& skel, const std::string& key) {
  if (!w.is_object()) return r.fail(key, "expected an object");
  Walker out;
  if (!w.contains("id") || !w["id"].is_string() || w["id"].get<std::string>().empty())
    return r.fail(key + ".id", "expected a non-empty string");
  out.id = w["id"].get<std::string>();
  if (!optional_string(w, "label", out.label)) return r.fail(key + ".label", "expected a string");
  out.source = w.value("source", json::object());
  if (w.contains("style")) {
    if (!w["style"].is_array()) return r.fail(key + ".style", "expected an array of numbers");
    for (const auto& v : w["style"]) {
      if (!finite_number(v)) return r.fail(key + ".style", "expected an array of numbers");
      out.style.push_back(v.get<double>());
    }
  }
  for (const char* k : {"frame_rate", "period", "seam_error"})
    if (!w.contains(k) || !finite_number(w[k])) return r.fail(key + "." + k, "expected a finite number");
  out.loop.frame_rate = w["frame_rate"].get<double>();
  out.period = w["period"].get<double>();
  out.seam_error = w["seam_error"].get<double>();
  if (out.loop.frame_rate <= 0) return r.fail(key + ".frame_rate", "must be positive");
  if (!w.contains("frames") || !w["frames"].is_array() || w["frames"].size() < 2)
    return r.fail(key + ".frames", "expected an array of at least 2 frames");
  out.loop.skeleton = skel;
  for (size_t i = 0; i < w["frames"].size(); ++i) {
    auto p = read_frame(r, w["frames"][i], skel.joint_count(), key + ".frames[" + std::to_string(i) + "]");
    if (!p) return p.error();
    out.loop.frames.push_back(std::move(*p));
  }
  return out;
}

}  // namespace

std::string compute_stimulus_set_hash(const StimulusSet& set) {
  Sha256 h;
  const Skeleton& s = set.walkers.empty() ? Skeleton{} : set.walkers.front().loop.skeleton;
  for (int j = 0; j < s.joint_count(); ++j) {
    hash_string(h, s.names[j]);
    hash_double(h, s.parents[j]);
    for (int k = 0; k < 3; ++k) hash_double(h, s.offsets[j][k]);
  }
  for (const Walker& w : set.walkers) {
    hash_string(h, w.id);
    hash_string(h, w.label);
    hash_double(h, w.loop.frame_rate);
    hash_double(h, static_cast<double>(w.loop.frames.size()));
    for (const Pose& p : w.loop.frames) {
      for (int k = 0; k < 3; ++k) hash_double(h, p.root_translation[k]);
      for (const Quat& q : p.local_rotations)
        for (int k = 0; k < 4; ++k) hash_double(h, q.coeffs()[k]);
    }
  }
  return h.hex_digest();
}

json walker_metadata(const StimulusSet& set) {
  json a = json::array();
  for (const Walker& w : set.walkers) {
    json m = {{"id", w.id}, {"label", w.label}, {"period", w.period},
              {"frames", w.loop.frame_count()}, {"frame_rate", w.loop.frame_rate},
              {"seam_error", w.seam_error}, {"source", w.source}};
    if (!w.style.empty()) m["style"] = w.style;
    a.push_back(m);
  }
  return a;
}

Status save_stimulus_set(const StimulusSet& set, const std::string& path) {
  json j;
  j["format"] = "plm-stimulus-set";
  j["version"] = 1;
  j["name"] = set.name;
  const Skeleton& s = set.walkers.empty() ? mannequin_skeleton() : set.walkers.front().loop.skeleton;
  json offs = json::array(), ends = json::array();
  for (int k = 0; k < s.joint_count(); ++k) {
    offs.push_back(vec_json(s.offsets[k]));
    ends.push_back(vec_json(s.end_offsets[k]));
  }
  j["skeleton"] = {{"names", s.names}, {"parents", s.parents}, {"offsets", offs}, {"end_offsets", ends}};
  j["style_names"] = set.style_names;
  json walkers = json::array();
  for (const Walker& w : set.walkers) {
    json frames = json::array();
    for (const Pose& p : w.loop.frames) frames.push_back(frame_json(p));
    json jw = {{"id", w.id}, {"label", w.label}, {"source", w.source}, {"frame_rate", w.loop.frame_rate},
               {"period", w.period}, {"seam_error", w.seam_error}, {"frames", frames}};
    if (!w.style.empty()) jw["style"] = w.style;
    walkers.push_back(jw);
  }
  j["walkers"] = walkers;
  j["hash"] = compute_stimulus_set_hash(set);
  std::ofstream out(path, std::ios::binary);
  if (!out) return InputError{path, "", "cannot open for writing"};
  out << j.dump() << "\n";
  out.close();
  if (!out) return InputError{path, "", "write failed"};
  return Ok{};
}

Result<StimulusSet> load_stimulus_set(const std::string& path) {
  const Reader r{path};
  std::ifstream in(path, std::ios::binary);
  if (!in) return InputError{path, "", "cannot open stimulus set"};
  // Parse from memory: nlohmann's stream adapter reads a character at a time
  // and was most of a headless session's start-up on a 4 MB set.
  std::string text;
  in.seekg(0, std::ios::end);
  text.resize(size_t(std::max<std::streamoff>(0, in.tellg())));
  in.seekg(0, std::ios::beg);
  in.read(text.data(), std::streamsize(text.size()));
  if (!in) return InputError{path, "", "cannot read stimulus set"};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    return InputError{path, "byte " + std::to_string(e.byte), "not a JSON stimulus set"};
  }
  std::string format;
  if (!j.is_object() || !optional_string(j, "format", format) || format != "plm-stimulus-set")
    return r.fail("format", "not a plm stimulus set (expected \"plm-stimulus-set\")");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    return r.fail("version", "unsupported stimulus set version (this build reads version 1)");
  StimulusSet set;
  if (!optional_string(j, "name", set.name)) return r.fail("name", "expected a string");
  if (j.contains("style_names") && j["style_names"].is_array())
    for (const auto& n : j["style_names"]) set.style_names.push_back(n.is_string() ? n.get<std::string>() : "");
  if (!j.contains("skeleton")) return r.fail("skeleton", "missing");
  auto skel = read_skeleton(r, j["skeleton"]);
  if (!skel) return skel.error();
  if (!j.contains("walkers") || !j["walkers"].is_array() || j["walkers"].empty())
    return r.fail("walkers", "expected a non-empty array");
  for (size_t i = 0; i < j["walkers"].size(); ++i) {
    auto w = read_walker(r, j["walkers"][i], *skel, "walkers[" + std::to_string(i) + "]");
    if (!w) return w.error();
    if (set.find(w->id)) return r.fail("walkers[" + std::to_string(i) + "].id", "duplicate walker id '" + w->id + "'");
    set.walkers.push_back(std::move(*w));
  }
  set.hash = compute_stimulus_set_hash(set);
  if (!j.contains("hash") || !j["hash"].is_string() || j["hash"].get<std::string>() != set.hash)
    return r.fail("hash", "content hash does not match the clip data (file edited or damaged)");
  return set;
}

Result<StimulusSet> open_stimulus_set(const std::string& path_or_builtin) {
  if (!std::filesystem::exists(path_or_builtin) && is_builtin_set_name(path_or_builtin))
    return builtin_stimulus_set(path_or_builtin);
  return load_stimulus_set(path_or_builtin);
}

}  // namespace plm
