#include "stimuli/stimulus_set.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "stimuli/json_reader.h"
#include "stimuli/mannequin.h"
#include "stimuli/base64.h"
#include "stimuli/input_file.h"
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

// One frame's values [tx,ty,tz, w,x,y,z per joint] as a pose: finite numbers
// and unit quaternions, whichever encoding they came in.
// A frame's values; its key in messages is `key`, or key[frame] when frame >= 0
// (built only for a message: a set has thousands of frames).
Result<Pose> pose_from_values(const Reader& r, const double* v, int joints, const std::string& key, long frame = -1) {
  auto at = [&] { return frame < 0 ? key : key + "[" + std::to_string(frame) + "]"; };
  const size_t want = 3 + 4 * static_cast<size_t>(joints);
  for (size_t i = 0; i < want; ++i)
    if (!std::isfinite(v[i])) return r.fail(at() + "[" + std::to_string(i) + "]", "expected a finite number");
  Pose p;
  p.root_translation = Vec3(v[0], v[1], v[2]);
  p.local_rotations.reserve(joints);
  for (int j = 0; j < joints; ++j) {
    Quat q(v[3 + 4 * j], v[4 + 4 * j], v[5 + 4 * j], v[6 + 4 * j]);
    if (std::abs(q.norm() - 1.0) > 1e-6) return r.fail(at(), "rotation of joint " + std::to_string(j) + " is not a unit quaternion");
    p.local_rotations.push_back(q);
  }
  return p;
}

// Version 1: one array of numbers per frame.
Result<std::vector<Pose>> read_frame_arrays(const Reader& r, const json& frames, int joints, const std::string& key) {
  if (!frames.is_array() || frames.size() < 2) return r.fail(key, "expected an array of at least 2 frames");
  const size_t want = 3 + 4 * static_cast<size_t>(joints);
  std::vector<Pose> out;
  std::vector<double> v(want);
  for (size_t i = 0; i < frames.size(); ++i) {
    const json& f = frames[i];
    const std::string at = key + "[" + std::to_string(i) + "]";
    if (!f.is_array() || f.size() != want)
      return r.fail(at, "expected " + std::to_string(want) + " numbers (3 + 4 per joint)");
    for (size_t k = 0; k < want; ++k) {
      if (!f[k].is_number()) return r.fail(at + "[" + std::to_string(k) + "]", "expected a finite number");
      v[k] = f[k].get<double>();
    }
    auto p = pose_from_values(r, v.data(), joints, at);
    if (!p) return p.error();
    out.push_back(std::move(*p));
  }
  return out;
}

double double_from_le(const uint8_t* b) {
  uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= uint64_t(b[i]) << (8 * i);
  double v;
  std::memcpy(&v, &bits, 8);
  return v;
}

// Version 2: {"encoding": "base64-f64le", "count", "values_per_frame", "data"}.
Result<std::vector<Pose>> read_frame_block(const Reader& r, const json& block, int joints, const std::string& key) {
  if (!block.is_object()) return r.fail(key, "expected a frame block object (format version 2)");
  JsonObjectReader f(block, r.file, key + ".");
  f.required("encoding").required("count").required("values_per_frame").required("data");
  std::string encoding;
  int count = 0, per_frame = 0;
  f.string("encoding", encoding);
  f.integer("count", count, 2, 1 << 24);
  f.integer("values_per_frame", per_frame, 3, 1 << 16);
  // The data read where it is, not copied (a walker's is 100 KB or more).
  const json* data_value = f.value("data");
  if (data_value && !data_value->is_string()) f.fail("data", "expected a string, found " + json_type_name(*data_value));
  if (auto e = f.finish()) return *e;
  const std::string& data = data_value->get_ref<const std::string&>();
  if (encoding != "base64-f64le") return r.fail(key + ".encoding", "unknown encoding \"" + printable(encoding) + "\" (expected \"base64-f64le\")");
  const size_t want = 3 + 4 * static_cast<size_t>(joints);
  if (static_cast<size_t>(per_frame) != want)
    return r.fail(key + ".values_per_frame", "expected " + std::to_string(want) + " (3 + 4 per joint), found " + std::to_string(per_frame));
  const auto bytes = base64_decode(data);
  if (!bytes) return r.fail(key + ".data", "not valid base64");
  if (bytes->size() != static_cast<size_t>(count) * want * 8)
    return r.fail(key + ".data", "holds " + std::to_string(bytes->size()) + " bytes, expected " +
                                     std::to_string(static_cast<size_t>(count) * want * 8) + " (count x values_per_frame x 8)");
  std::vector<Pose> out;
  out.reserve(count);
  std::vector<double> v(want);
  for (int i = 0; i < count; ++i) {
    for (size_t k = 0; k < want; ++k) v[k] = double_from_le(bytes->data() + (i * want + k) * 8);
    auto p = pose_from_values(r, v.data(), joints, key, i);
    if (!p) return p.error();
    out.push_back(std::move(*p));
  }
  return out;
}

json frame_block(const std::vector<Pose>& frames) {
  std::vector<uint8_t> bytes;
  auto put = [&](double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    for (int i = 0; i < 8; ++i) bytes.push_back(uint8_t(bits >> (8 * i)));
  };
  const size_t per_frame = frames.empty() ? 3 : 3 + 4 * frames.front().local_rotations.size();
  bytes.reserve(frames.size() * per_frame * 8);
  for (const Pose& p : frames) {
    for (int k = 0; k < 3; ++k) put(p.root_translation[k]);
    for (const Quat& q : p.local_rotations) put(q.w()), put(q.x()), put(q.y()), put(q.z());
  }
  return {{"encoding", "base64-f64le"}, {"count", frames.size()}, {"values_per_frame", per_frame},
          {"data", base64_encode(bytes.data(), bytes.size())}};
}

Result<Walker> read_walker(const Reader& r, const json& w, const Skeleton& skel, int version, const std::string& key) {
  // Sets are written by plm-stimuli and may carry keys a newer version adds.
  JsonObjectReader f(w, r.file, key + ".", UnknownKeys::allowed);
  f.required("id").required("frame_rate").required("period").required("seam_error").required("frames");
  Walker out;
  f.nonempty_string("id", out.id);
  f.string("label", out.label);
  if (const json* source = f.value("source")) {
    if (!source->is_object()) f.fail("source", "expected an object");
    else out.source = source->dump();
  }
  f.numbers("style", out.style);
  f.number("frame_rate", out.loop.frame_rate, 1e-9, 1e6);
  f.number("period", out.period, 0, 1e6);
  f.number("seam_error", out.seam_error, 0, 1e6);
  const json* frames = f.value("frames");
  if (auto e = f.finish()) return *e;
  out.loop.skeleton = skel;
  auto poses = version == 1 ? read_frame_arrays(r, *frames, skel.joint_count(), key + ".frames")
                            : read_frame_block(r, *frames, skel.joint_count(), key + ".frames");
  if (!poses) return poses.error();
  out.loop.frames = std::move(*poses);
  return out;
}

// The source as written: an object, {} when unknown; text that is not a JSON
// object (set by a caller) is kept as {"text": ...} rather than lost.
json source_json(const Walker& w) {
  if (w.source.empty()) return json::object();
  json j = json::parse(w.source, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return {{"text", w.source}};
  return j;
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
    // The frames' doubles as little-endian bytes, one update per frame (the
    // same bytes as hash_double on each, a few times faster). On a
    // little-endian machine those are the doubles' own bytes: copied whole.
    std::vector<uint8_t> bytes;
    for (const Pose& p : w.loop.frames) {
      bytes.resize(8 * (3 + 4 * p.local_rotations.size()));
      uint8_t* out = bytes.data();
      auto put = [&](const double* v, int n) {
        if constexpr (std::endian::native == std::endian::little) {
          std::memcpy(out, v, 8 * static_cast<size_t>(n));
          out += 8 * n;
        } else {
          for (int k = 0; k < n; ++k) {
            uint64_t bits;
            std::memcpy(&bits, &v[k], 8);
            for (int i = 0; i < 8; ++i) *out++ = uint8_t(bits >> (8 * i));
          }
        }
      };
      put(p.root_translation.data(), 3);
      for (const Quat& q : p.local_rotations) put(q.coeffs().data(), 4);
      h.update(bytes.data(), bytes.size());
    }
  }
  return h.hex_digest();
}

std::string walker_metadata(const StimulusSet& set) {
  json a = json::array();
  for (const Walker& w : set.walkers) {
    json m = {{"id", w.id}, {"label", w.label}, {"period", w.period},
              {"frames", w.loop.frame_count()}, {"frame_rate", w.loop.frame_rate},
              {"seam_error", w.seam_error}, {"source", source_json(w)}};
    if (!w.style.empty()) m["style"] = w.style;
    a.push_back(m);
  }
  return a.dump();
}

std::vector<std::string> StimulusSetSummary::ids() const {
  std::vector<std::string> out;
  for (const WalkerSummary& w : walkers) out.push_back(w.id);
  return out;
}

StimulusSetSummary summarize(const StimulusSet& set) {
  StimulusSetSummary s;
  s.name = set.name;
  s.style_names = set.style_names;
  for (const Walker& w : set.walkers) s.walkers.push_back({w.id, w.label, w.style});
  s.hash = set.hash.empty() ? compute_stimulus_set_hash(set) : set.hash;
  s.walker_metadata = walker_metadata(set);
  return s;
}

Status save_stimulus_set(const StimulusSet& set, const std::string& path, int version) {
  if (version != 1 && version != 2) return InputError{path, "", "cannot write stimulus set version " + std::to_string(version) + " (1 or 2)"};
  json j;
  j["format"] = "plm-stimulus-set";
  j["version"] = version;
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
    if (version == 1)
      for (const Pose& p : w.loop.frames) frames.push_back(frame_json(p));
    else
      frames = frame_block(w.loop.frames);
    json jw = {{"id", w.id}, {"label", w.label}, {"source", source_json(w)}, {"frame_rate", w.loop.frame_rate},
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
  auto j = read_json_file(path, "stimulus set");
  if (!j) return j.error();
  if (!j->is_object() || !j->contains("format") || (*j)["format"] != "plm-stimulus-set")
    return r.fail("format", "not a plm stimulus set (expected \"plm-stimulus-set\")");
  JsonObjectReader f(*j, path, "", UnknownKeys::allowed);
  f.required("version").required("skeleton").required("walkers").required("hash");
  f.ignore("format");
  int version = 0;
  f.integer("version", version, 0, 1 << 30);
  if (!f.failed() && f.has("version") && version != 1 && version != 2)
    f.fail("version", "unsupported stimulus set version " + std::to_string(version) + " (this build reads versions 1 and 2)");
  StimulusSet set;
  f.string("name", set.name);
  f.strings("style_names", set.style_names);
  const json* skeleton = f.value("skeleton");
  const json* walkers = f.value("walkers");
  std::string hash;
  f.string("hash", hash);
  if (auto e = f.finish()) return *e;
  auto skel = read_skeleton(r, *skeleton);
  if (!skel) return skel.error();
  if (!walkers->is_array() || walkers->empty()) return r.fail("walkers", "expected a non-empty array");
  for (size_t i = 0; i < walkers->size(); ++i) {
    auto w = read_walker(r, (*walkers)[i], *skel, version, "walkers[" + std::to_string(i) + "]");
    if (!w) return w.error();
    if (set.find(w->id)) return r.fail("walkers[" + std::to_string(i) + "].id", "duplicate walker id '" + w->id + "'");
    set.walkers.push_back(std::move(*w));
  }
  set.hash = compute_stimulus_set_hash(set);
  if (hash != set.hash) return r.fail("hash", "content hash does not match the clip data (file edited or damaged)");
  return set;
}

}  // namespace plm
