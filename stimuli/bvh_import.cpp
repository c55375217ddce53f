#include "stimuli/bvh_import.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace plm {

namespace {

// Channel kinds in the order a BVH CHANNELS line may list them.
enum Channel : unsigned char { x_pos, y_pos, z_pos, x_rot, y_rot, z_rot };

struct JointChannels {
  std::vector<Channel> channels;  // as listed
  int first_value = 0;            // index of its first value in a frame line
  bool has_position = false;
};

// A cursor over the text that knows its line number. Whitespace is space,
// tab, CR and LF, so CRLF, LF and mixed files read alike.
class Cursor {
 public:
  Cursor(std::string_view text) : p_(text.data()), end_(text.data() + text.size()) {}

  int line() const { return line_; }
  bool at_end() const { return p_ >= end_; }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }

  // Skips spaces, tabs and line breaks.
  void skip_space() {
    while (p_ < end_) {
      const char c = *p_;
      if (c == '\n') ++line_;
      else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') return;
      ++p_;
    }
  }
  // Skips spaces and tabs (and CR) but not LF; returns true at end of line/file.
  bool skip_blank_to_eol() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\f' || *p_ == '\v')) ++p_;
    return p_ >= end_ || *p_ == '\n';
  }
  // Consumes the LF at the cursor if there is one.
  void eat_eol() {
    if (p_ < end_ && *p_ == '\n') { ++p_; ++line_; }
  }

  // Next whitespace-delimited word ('{' and '}' are words of their own).
  std::string_view word() {
    skip_space();
    const char* s = p_;
    if (p_ < end_ && (*p_ == '{' || *p_ == '}')) return std::string_view(p_++, 1);
    while (p_ < end_ && !is_space(*p_) && *p_ != '{' && *p_ != '}') ++p_;
    return std::string_view(s, static_cast<size_t>(p_ - s));
  }
  // Rest of the current line, trimmed (for joint names, which may hold spaces).
  std::string_view rest_of_line() {
    skip_blank_to_eol();
    const char* s = p_;
    while (p_ < end_ && *p_ != '\n') ++p_;
    const char* e = p_;
    while (e > s && is_space(e[-1])) --e;
    return std::string_view(s, static_cast<size_t>(e - s));
  }
  // Parses one number on the current line. Returns 0 ok, 1 end of line,
  // 2 not a number (token in `bad`), 3 not finite.
  int number_on_line(double& out, std::string_view& bad) {
    if (skip_blank_to_eol()) return 1;
    const char* s = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    const char* b = s;
    if (b < p_ && *b == '+') ++b;  // from_chars rejects a leading '+'
    auto r = std::from_chars(b, p_, out, std::chars_format::general);
    bad = std::string_view(s, static_cast<size_t>(p_ - s));
    if (r.ec != std::errc() || r.ptr != p_ || b == p_) {
      // from_chars reports out-of-range for huge exponents: treat as non-finite.
      if (r.ec == std::errc::result_out_of_range && r.ptr == p_) return 3;
      return 2;
    }
    if (!std::isfinite(out)) return 3;
    return 0;
  }

  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
  }

 private:
  const char* p_;
  const char* end_;
  int line_ = 1;
};

}  // namespace


namespace {

std::string quoted(std::string_view w) {
  if (w.empty()) return "end of file";
  return "'" + printable(w.substr(0, 40)) + (w.size() > 40 ? "...'" : "'");
}

// Numbers in messages: short, and as large as they are (1e+300 stays 1e+300).
std::string number(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// Builds the parent-relative rotation of one joint from its listed rotation
// channels: BVH applies them in listed order, R = R_c1 * R_c2 * R_c3.
Quat rotation_from_channels(const JointChannels& jc, const double* values) {
  Quat q = Quat::Identity();
  for (size_t c = 0; c < jc.channels.size(); ++c) {
    const Channel ch = jc.channels[c];
    if (ch < x_rot) continue;
    // Degrees to radians, half angle for the quaternion.
    const double h = values[jc.first_value + static_cast<int>(c)] * (M_PI / 360.0);
    const double s = std::sin(h), w = std::cos(h);
    const Quat r = ch == x_rot ? Quat(w, s, 0, 0) : ch == y_rot ? Quat(w, 0, s, 0) : Quat(w, 0, 0, s);
    q = q * r;
  }
  return q.normalized();
}

// The joint's translation for a frame: its OFFSET with each listed position
// channel replacing that component.
Vec3 translation_from_channels(const JointChannels& jc, const double* values, const Vec3& offset) {
  Vec3 t = offset;
  for (size_t c = 0; c < jc.channels.size(); ++c) {
    const Channel ch = jc.channels[c];
    if (ch <= z_pos) t[ch] = values[jc.first_value + static_cast<int>(c)];
  }
  return t;
}

// Size of a skeleton in file units: the longest leaf-to-leaf path through the
// tree (bone lengths summed, End Sites included). It does not depend on the
// rest pose (T-pose, A-pose or bones along +X), which a rest-pose height would.
double skeleton_span(const Skeleton& s) {
  const int n = s.joint_count();
  // depth[j]: longest downward path from joint j to a leaf tip.
  std::vector<double> depth(n, 0.0);
  double best = 0.0;
  for (int j = n - 1; j >= 0; --j) {
    double first = s.end_offsets[j].norm(), second = 0.0;
    for (int c : s.children(j)) {
      const double d = depth[c] + s.offsets[c].norm();
      if (d > first) { second = first; first = d; }
      else if (d > second) second = d;
    }
    depth[j] = first;
    best = std::max(best, first + second);
  }
  return best;
}

// Finite but absurd numbers (a root 1e300 units away, an OFFSET of -6.5e300)
// would flow into the loop as garbage; refuse them once the unit is known.
constexpr double kMaxMetres = 1000.0;
constexpr double kMaxDegrees = 1e5;  // unwrapped yaw of a long turning take stays far below

std::optional<InputError> check_magnitudes(const Skeleton& skel, const std::vector<JointChannels>& jchan,
                                           const std::array<std::vector<int>, 2>& offset_lines,
                                           const std::vector<double>& values,
                                           const std::vector<int>& frame_line, double scale) {
  static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  const int n = skel.joint_count();
  auto joint = [&](int j) { return "joint " + quoted(std::string_view(skel.names[j])) + ": "; };
  for (int j = 0; j < n; ++j)
    for (int e = 0; e < 2; ++e)
      for (int k = 0; k < 3; ++k) {
        const Vec3& o = e == 0 ? skel.offsets[j] : skel.end_offsets[j];
        if (!(std::abs(o[k] * scale) <= kMaxMetres))
          return InputError{"", "line " + std::to_string(offset_lines[e][j]),
                            joint(j) + (e == 0 ? "OFFSET" : "End Site OFFSET") + " value " + number(o[k]) + " is " + number(o[k] * scale) +
                                " m, beyond 1 km"};
      }
  const size_t value_count = frame_line.empty() ? 0 : values.size() / frame_line.size();
  for (size_t f = 0; f < frame_line.size(); ++f) {
    const double* row = values.data() + f * value_count;
    for (int j = 0; j < n; ++j)
      for (size_t c = 0; c < jchan[j].channels.size(); ++c) {
        const Channel ch = jchan[j].channels[c];
        const double v = row[jchan[j].first_value + static_cast<int>(c)];
        const bool rot = ch >= x_rot;
        if (rot ? std::abs(v) <= kMaxDegrees : std::abs(v * scale) <= kMaxMetres) continue;
        const std::string what = rot ? number(v) + " degrees, beyond " + number(kMaxDegrees)
                                     : number(v) + " is " + number(v * scale) + " m, beyond 1 km";
        return InputError{"", "line " + std::to_string(frame_line[f]),
                          "frame " + std::to_string(f) + ": " + joint(j) + names[ch] + " " + what};
      }
  }
  return std::nullopt;
}

}  // namespace

double metres_per_unit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::metres: return 1.0;
    case LengthUnit::centimetres: return 0.01;
    case LengthUnit::inches: return 0.0254;
    case LengthUnit::cmu: return 0.056444;
    case LengthUnit::automatic: return 1.0;
  }
  return 1.0;
}

const char* to_string(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::automatic: return "automatic";
    case LengthUnit::metres: return "metres";
    case LengthUnit::centimetres: return "centimetres";
    case LengthUnit::inches: return "inches";
    case LengthUnit::cmu: return "cmu";
  }
  return "automatic";
}

std::optional<LengthUnit> parse_length_unit(std::string_view t) {
  if (t == "automatic" || t == "auto") return LengthUnit::automatic;
  if (t == "metres" || t == "meters" || t == "m") return LengthUnit::metres;
  if (t == "centimetres" || t == "centimeters" || t == "cm") return LengthUnit::centimetres;
  if (t == "inches" || t == "in") return LengthUnit::inches;
  if (t == "cmu") return LengthUnit::cmu;
  return std::nullopt;
}

Result<BvhClip> parse_bvh(std::string_view text, const std::string& name, const BvhImportOptions& options) {
  // Editors on Windows save UTF-8 with a byte-order mark; it is not content.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  Cursor cur(text);
  auto fail = [&](const std::string& message, int line = -1) -> InputError {
    return InputError{name, "line " + std::to_string(line < 0 ? cur.line() : line), message};
  };

  // ---- HIERARCHY ----
  std::string_view w = cur.word();
  if (w != "HIERARCHY") return fail("expected HIERARCHY, found " + quoted(w));
  w = cur.word();
  if (w != "ROOT") return fail("expected ROOT, found " + quoted(w));

  Skeleton skel;
  std::vector<JointChannels> jchan;
  std::vector<int> stack;  // open joints; -2 marks an End Site block
  int value_count = 0;
  bool expect_joint_name = true;  // just read ROOT/JOINT
  // Deep nesting is never a real skeleton; a bound keeps hostile input cheap.
  constexpr int kMaxJoints = 10000;
  // No rig names a joint with more than a few dozen bytes; the cap keeps name
  // lookups and messages cheap on hostile input.
  constexpr size_t kMaxNameBytes = 256;
  std::vector<int> offset_line, end_line;  // per joint, for value errors found after unit scaling

  while (true) {
    if (expect_joint_name) {
      const int line = cur.line();
      std::string_view jn = cur.rest_of_line();
      if (jn.empty() || jn == "{") return fail("joint without a name", line);
      if (jn.size() > kMaxNameBytes)
        return fail("joint name " + quoted(jn) + " is " + std::to_string(jn.size()) + " bytes, longer than " +
                        std::to_string(kMaxNameBytes),
                    line);
      if (jn.find_first_of("{}") != std::string_view::npos)
        return fail("joint name " + quoted(jn) + " contains a brace", line);
      if (skel.find(std::string(jn))) return fail("duplicate joint name " + quoted(jn), line);
      if (skel.joint_count() >= kMaxJoints) return fail("more than 10000 joints", line);
      skel.names.emplace_back(jn);
      skel.parents.push_back(stack.empty() ? -1 : stack.back());
      skel.offsets.push_back(Vec3::Zero());
      skel.end_offsets.push_back(Vec3::Zero());
      offset_line.push_back(line);
      end_line.push_back(line);
      jchan.emplace_back();
      w = cur.word();
      if (w != "{") return fail("expected '{' after joint " + quoted(jn) + ", found " + quoted(w));
      stack.push_back(skel.joint_count() - 1);
      expect_joint_name = false;
      continue;
    }
    cur.skip_space();
    const int line = cur.line();
    w = cur.word();
    if (w.empty()) return fail("unexpected end of file in HIERARCHY (unbalanced braces)");
    const bool in_end_site = !stack.empty() && stack.back() == -2;
    if (w == "OFFSET") {
      Vec3 o;
      for (int k = 0; k < 3; ++k) {
        std::string_view bad;
        const int r = cur.number_on_line(o[k], bad);
        if (r == 1) return fail("OFFSET needs 3 numbers", line);
        if (r == 2) return fail("OFFSET value " + quoted(bad) + " is not a number", line);
        if (r == 3) return fail("OFFSET value " + quoted(bad) + " is not finite", line);
      }
      if (stack.empty()) return fail("OFFSET outside a joint", line);
      if (in_end_site) {
        // The End Site belongs to the joint below it on the stack.
        skel.end_offsets[stack[stack.size() - 2]] = o;
        end_line[stack[stack.size() - 2]] = line;
      } else {
        skel.offsets[stack.back()] = o;
        offset_line[stack.back()] = line;
      }
    } else if (w == "CHANNELS") {
      if (stack.empty() || in_end_site) return fail("CHANNELS outside a joint", line);
      std::string_view cw = cur.word();
      int n = 0;
      auto r = std::from_chars(cw.data(), cw.data() + cw.size(), n);
      if (r.ec != std::errc() || r.ptr != cw.data() + cw.size() || n < 0 || n > 6)
        return fail("CHANNELS count " + quoted(cw) + " is not 0 to 6", line);
      JointChannels& jc = jchan[stack.back()];
      if (!jc.channels.empty()) return fail("second CHANNELS line for one joint", line);
      jc.first_value = value_count;
      for (int k = 0; k < n; ++k) {
        std::string_view c = cur.word();
        Channel ch;
        if (c == "Xposition") ch = x_pos;
        else if (c == "Yposition") ch = y_pos;
        else if (c == "Zposition") ch = z_pos;
        else if (c == "Xrotation") ch = x_rot;
        else if (c == "Yrotation") ch = y_rot;
        else if (c == "Zrotation") ch = z_rot;
        else return fail("unknown channel " + quoted(c), line);
        if (std::find(jc.channels.begin(), jc.channels.end(), ch) != jc.channels.end())
          return fail("channel " + quoted(c) + " listed twice", line);
        if (ch <= z_pos) jc.has_position = true;
        jc.channels.push_back(ch);
      }
      value_count += n;
    } else if (w == "JOINT") {
      if (stack.empty() || in_end_site) return fail("JOINT outside a joint", line);
      expect_joint_name = true;
    } else if (w == "End") {
      if (stack.empty() || in_end_site) return fail("End Site outside a joint", line);
      std::string_view s = cur.word();
      if (s != "Site") return fail("expected 'End Site', found 'End " + printable(s.substr(0, 40)) + "'", line);
      std::string_view b = cur.word();
      if (b != "{") return fail("expected '{' after End Site, found " + quoted(b));
      stack.push_back(-2);
    } else if (w == "}") {
      if (stack.empty()) return fail("unbalanced '}'", line);
      stack.pop_back();
      if (stack.empty()) break;  // the root closed: the hierarchy is complete
    } else if (w == "ROOT") {
      return fail("a second ROOT inside the hierarchy (unbalanced braces)", line);
    } else if (w == "MOTION") {
      return fail("MOTION before the hierarchy is closed (unbalanced braces)", line);
    } else {
      return fail("unexpected " + quoted(w) + " in HIERARCHY", line);
    }
  }

  w = cur.word();
  if (w == "ROOT") return fail("more than one ROOT (only one skeleton per file is supported)");
  if (w == "}") return fail("unbalanced '}'");
  if (w != "MOTION") return fail("expected MOTION, found " + quoted(w));
  if (value_count == 0) return fail("the hierarchy declares no channels");

  // ---- MOTION header ----
  w = cur.word();
  if (w != "Frames:") {
    if (w == "Frames") {
      if (cur.word() != ":") return fail("expected 'Frames:'");
    } else {
      return fail("expected 'Frames:', found " + quoted(w));
    }
  }
  const int frames_line = cur.line();
  std::string_view fw = cur.word();
  long long declared = -1;
  {
    auto r = std::from_chars(fw.data(), fw.data() + fw.size(), declared);
    if (r.ec == std::errc::result_out_of_range) return fail("frame count " + quoted(fw) + " is too large", frames_line);
    if (r.ec != std::errc() || r.ptr != fw.data() + fw.size())
      return fail("frame count " + quoted(fw) + " is not a whole number", frames_line);
  }
  if (declared < 0) return fail("negative frame count", frames_line);
  if (declared == 0) return fail("the file has zero frames", frames_line);
  if (declared > 100000000) return fail("frame count " + std::to_string(declared) + " is too large", frames_line);
  w = cur.word();
  if (w != "Frame") return fail("expected 'Frame Time:', found " + quoted(w));
  w = cur.word();
  if (w != "Time:") return fail("expected 'Frame Time:', found 'Frame " + printable(w.substr(0, 40)) + "'");
  const int time_line = cur.line();
  double frame_time = 0.0;
  {
    std::string_view bad;
    const int r = cur.number_on_line(frame_time, bad);
    if (r == 1) return fail("Frame Time has no value", time_line);
    if (r != 0) return fail("Frame Time " + quoted(bad) + " is not a number", time_line);
    if (!(frame_time > 0.0)) return fail("Frame Time must be positive", time_line);
    // Capture runs at tens to hundreds of Hz; outside 1 to 10000 Hz the value
    // is a typo or corruption, and later stages size buffers by the rate.
    const double rate = 1.0 / frame_time;
    if (!(rate >= 1.0 && rate <= 10000.0))
      return fail("Frame Time " + quoted(bad) + " s is " + number(rate) +
                      " frames per second, outside 1 to 10000",
                  time_line);
    if (!cur.skip_blank_to_eol()) return fail("unexpected text after Frame Time", time_line);
  }
  // Each value takes at least two bytes ("0 "), so a file cannot hold more
  // frames than this; refusing larger counts keeps allocation bounded.
  const long long holdable = static_cast<long long>(cur.remaining() / (2 * static_cast<size_t>(value_count))) + 1;
  if (declared > holdable)
    return fail("Frames: " + std::to_string(declared) + " is more than the file holds (truncated MOTION?)", frames_line);
  const int frames = static_cast<int>(declared);

  // ---- frame lines ----
  std::vector<double> values(static_cast<size_t>(frames) * value_count);
  std::vector<int> frame_line(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    // Skip blank lines between frames.
    cur.skip_blank_to_eol();
    while (!cur.at_end() && cur.skip_blank_to_eol()) {
      cur.eat_eol();
      if (cur.at_end()) break;
    }
    if (cur.at_end())
      return fail("truncated MOTION: Frames: " + std::to_string(frames) + " but only " + std::to_string(f) +
                  " frame lines");
    const int line = cur.line();
    frame_line[f] = line;
    double* row = values.data() + static_cast<size_t>(f) * value_count;
    for (int k = 0; k < value_count; ++k) {
      std::string_view bad;
      const int r = cur.number_on_line(row[k], bad);
      if (r == 1)
        return fail("frame " + std::to_string(f) + " has " + std::to_string(k) + " values, expected " +
                        std::to_string(value_count),
                    line);
      if (r == 2) return fail("value " + quoted(bad) + " is not a number", line);
      if (r == 3) return fail("value " + quoted(bad) + " is not finite", line);
    }
    if (!cur.skip_blank_to_eol())
      return fail("frame " + std::to_string(f) + " has more than " + std::to_string(value_count) + " values", line);
    cur.eat_eol();
  }
  cur.skip_space();
  if (!cur.at_end()) return fail("more frame lines than Frames: " + std::to_string(frames));

  // ---- frame range ----
  const int first = options.first_frame;
  const int last = options.last_frame < 0 ? frames - 1 : options.last_frame;
  if (first < 0 || first >= frames)
    return InputError{name, "", "first frame " + std::to_string(first) + " is outside the file's " +
                                    std::to_string(frames) + " frames"};
  if (last >= frames || last < first)
    return InputError{name, "", "last frame " + std::to_string(options.last_frame) + " is outside frames " +
                                    std::to_string(first) + ".." + std::to_string(frames - 1)};

  // A Pose holds a quaternion per joint, channels or not, so thousands of joints without
  // channels could make the clip far larger than the text; bound it by the file's size.
  const double pose_bytes = double(last - first + 1) * skel.joint_count() * sizeof(Quat);
  if (pose_bytes > 16.0 * static_cast<double>(text.size()) + double(64 << 20))
    return fail(std::to_string(last - first + 1) + " frames of " + std::to_string(skel.joint_count()) +
                    " joints would take " + std::to_string(static_cast<long long>(pose_bytes) >> 20) +
                    " MiB, more than 16 times the file's size (joints without channels?)",
                frames_line);

  // ---- units ----
  BvhClip out;
  out.frames_in_file = frames;
  LengthUnit unit = options.units;
  if (unit == LengthUnit::automatic) {
    // A standing adult is about 1.7 m, 30 CMU units, 67 in, 170 cm tall;
    // the tree span (toe to fingertip through the trunk) is about 1.2 to
    // 1.5 times the height. Thresholds sit between neighbouring units.
    const double height = skeleton_span(skel) / 1.35;
    unit = height < 6.0 ? LengthUnit::metres
           : height < 45.0 ? LengthUnit::cmu
           : height < 110.0 ? LengthUnit::inches
                            : LengthUnit::centimetres;
  }
  const double scale = metres_per_unit(unit);
  out.detected_scale = scale;
  out.unit_used = unit;
  if (auto bad = check_magnitudes(skel, jchan, {offset_line, end_line}, values, frame_line, scale)) {
    bad->file = name;
    return *bad;
  }

  // Z up to Y up: a -90 degree turn about X maps (x, y, z) to (x, z, -y).
  const bool z_up = options.up == UpAxis::z;
  const Quat to_y_up = z_up ? Quat(Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitX())) : Quat::Identity();
  auto axis = [&](const Vec3& v) { return Vec3(z_up ? Vec3(v.x(), v.z(), -v.y()) : v); };

  const int n = skel.joint_count();
  // Joints with position channels below the root: a joint whose parent is a
  // root with no other child carries the take's trajectory (Bandai's Hips),
  // so its translation moves the root; any other keeps its mean translation.
  std::vector<int> root_children = skel.children(0);
  const int carrier = (root_children.size() == 1 && jchan[root_children[0]].has_position) ? root_children[0] : -1;
  const int kept = last - first + 1;
  for (int j = 1; j < n; ++j) {
    if (!jchan[j].has_position || j == carrier) continue;
    Vec3 sum = Vec3::Zero();
    for (int f = first; f <= last; ++f)
      sum += translation_from_channels(jchan[j], values.data() + static_cast<size_t>(f) * value_count, skel.offsets[j]);
    skel.offsets[j] = sum / kept;
  }

  Clip& clip = out.clip;
  clip.frame_rate = 1.0 / frame_time;
  clip.frames.resize(kept);
  for (int f = first; f <= last; ++f) {
    const double* row = values.data() + static_cast<size_t>(f) * value_count;
    Pose& pose = clip.frames[f - first];
    pose.local_rotations.resize(n);
    for (int j = 0; j < n; ++j) {
      const Quat q = rotation_from_channels(jchan[j], row);
      pose.local_rotations[j] = z_up ? (to_y_up * q * to_y_up.conjugate()).normalized() : q;
    }
    // Position channels replace the OFFSET, so the root translation is the
    // difference between the channel position and the OFFSET.
    Vec3 t = translation_from_channels(jchan[0], row, skel.offsets[0]) - skel.offsets[0];
    if (carrier >= 0) {
      const Vec3 tc = translation_from_channels(jchan[carrier], row, skel.offsets[carrier]);
      t += rotation_from_channels(jchan[0], row) * (tc - skel.offsets[carrier]);
    }
    pose.root_translation = axis(t * scale);
  }
  for (int j = 0; j < n; ++j) {
    skel.offsets[j] = axis(skel.offsets[j] * scale);
    skel.end_offsets[j] = axis(skel.end_offsets[j] * scale);
  }
  clip.skeleton = std::move(skel);
  return out;
}


Result<BvhClip> import_bvh(const std::string& path, const BvhImportOptions& options) {
  // One allocation of the file's size: memory follows what the file holds.
  auto text = read_input_file(path, "BVH file", kMaxBvhBytes);
  if (!text) return text.error();
  return parse_bvh(*text, path, options);
}

}  // namespace plm
