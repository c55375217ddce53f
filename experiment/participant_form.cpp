#include "experiment/participant_form.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <utility>

#include "experiment/screen_text.h"

namespace plm::experiment {

namespace {

std::u32string trimmed(const std::u32string& s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == U' ' || s[a] == U'\t')) ++a;
  while (b > a && (s[b - 1] == U' ' || s[b - 1] == U'\t')) --b;
  return s.substr(a, b - a);
}

// A number as typed ("34", "1.5", "1,5"), or nullopt.
std::optional<nlohmann::json> parse_number(std::string s) {
  std::replace(s.begin(), s.end(), ',', '.');
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(x)) return std::nullopt;
  if (s.find_first_of(".eE") == std::string::npos && std::abs(x) < 1e15) return nlohmann::json(static_cast<long long>(x));
  return nlohmann::json(x);
}

bool allowed_in_number(char32_t c) { return (c >= U'0' && c <= U'9') || c == U'.' || c == U',' || c == U'-' || c == U'+'; }

// check_demographic_field's message, as a participant reads it beside the field.
std::string for_the_participant(const std::string& m) {
  if (m.rfind("required", 0) == 0) return "required";
  const size_t found = m.find(", found ");
  return found == std::string::npos ? m : m.substr(0, found);
}

}  // namespace

ParticipantForm::ParticipantForm(std::vector<DemographicField> fields, std::string submit_label)
    : fields_(std::move(fields)), submit_label_(std::move(submit_label)) {
  texts_.resize(fields_.size());
  cursors_.assign(fields_.size(), 0);
  choices_.assign(fields_.size(), -1);
  touched_.assign(fields_.size(), false);
}

std::string ParticipantForm::text(int field) const { return encode_utf8(texts_[size_t(field)]); }

nlohmann::json ParticipantForm::value(int field) const {
  const DemographicField& f = fields_[size_t(field)];
  if (f.kind == FieldKind::choice) {
    const int c = choices_[size_t(field)];
    return c < 0 ? nlohmann::json(nullptr) : nlohmann::json(f.options[size_t(c)]);
  }
  const std::string t = encode_utf8(trimmed(texts_[size_t(field)]));
  if (t.empty()) return nullptr;
  if (f.kind == FieldKind::number) {
    if (auto n = parse_number(t)) return *n;
  }
  return t;
}

nlohmann::json ParticipantForm::answers() const {
  nlohmann::json a = nlohmann::json::object();
  for (int i = 0; i < size(); ++i) a[fields_[size_t(i)].name] = value(i);
  return a;
}

std::string ParticipantForm::error(int field) const {
  const nlohmann::json v = value(field);
  // An empty required field is pointed out when continuing, not while moving through the form.
  if (v.is_null() && submit_attempts_ == 0) return "";
  if (!touched_[size_t(field)] && submit_attempts_ == 0) return "";
  const std::string m = check_demographic_field(fields_[size_t(field)], v);
  return m.empty() ? "" : for_the_participant(m);
}

bool ParticipantForm::errors_visible() const {
  for (int i = 0; i < size(); ++i)
    if (!error(i).empty()) return true;
  return false;
}

void ParticipantForm::leave(int field) {
  if (field >= 0 && field < size()) touched_[size_t(field)] = true;
}

void ParticipantForm::move_focus(int to) {
  if (to == focus_) return;
  leave(focus_);
  focus_ = to;
  if (focus_ < size() && is_box(focus_)) cursors_[size_t(focus_)] = int(texts_[size_t(focus_)].size());
}

bool ParticipantForm::pick(int field, int option) {
  const DemographicField& f = fields_[size_t(field)];
  if (option < -1 || option >= int(f.options.size())) return false;
  if (choices_[size_t(field)] == option) return false;
  choices_[size_t(field)] = option;
  return true;
}

bool ParticipantForm::key(FormKey k) {
  if (done_) return false;
  const int n = size();
  switch (k) {
    case FormKey::next: move_focus(focus_ >= n ? 0 : focus_ + 1); return true;
    case FormKey::previous: move_focus(focus_ <= 0 ? n : focus_ - 1); return true;
    case FormKey::enter:
      if (focus_ >= n) return submit(), true;
      move_focus(focus_ + 1);
      return true;
    default: break;
  }
  if (focus_ >= n) return k == FormKey::space ? (submit(), true) : false;
  const size_t i = size_t(focus_);
  if (!is_box(focus_)) {
    const int options = int(fields_[i].options.size()), c = choices_[i];
    if (k == FormKey::right || k == FormKey::space) return pick(focus_, c < 0 ? 0 : (c + 1) % options);
    if (k == FormKey::left) return pick(focus_, c < 0 ? options - 1 : (c - 1 + options) % options);
    if (k == FormKey::backspace || k == FormKey::del) return pick(focus_, -1);
    return false;
  }
  std::u32string& t = texts_[i];
  int& cur = cursors_[i];
  cur = std::clamp(cur, 0, int(t.size()));
  switch (k) {
    case FormKey::backspace:
      if (cur == 0) return false;
      t.erase(size_t(--cur), 1);
      return true;
    case FormKey::del:
      if (cur >= int(t.size())) return false;
      t.erase(size_t(cur), 1);
      return true;
    case FormKey::left: return cur > 0 ? (--cur, true) : false;
    case FormKey::right: return cur < int(t.size()) ? (++cur, true) : false;
    case FormKey::home: return std::exchange(cur, 0) != 0;
    case FormKey::end: return std::exchange(cur, int(t.size())) != int(t.size());
    default: return false;  // space arrives as a typed character
  }
}

bool ParticipantForm::type(char32_t c) {
  if (done_ || focus_ >= size() || c < 0x20 || c == 0x7F || c > 0x10FFFF || (c >= 0xD800 && c <= 0xDFFF)) return false;
  const size_t i = size_t(focus_);
  if (!is_box(focus_)) {
    // Digits pick the option of that number.
    if (c >= U'1' && c <= U'9') return pick(focus_, int(c - U'1'));
    return false;
  }
  if (fields_[i].kind == FieldKind::number && !allowed_in_number(c)) return false;
  std::u32string& t = texts_[i];
  if (encode_utf8(t).size() + encode_utf8(c).size() > kMaxTextAnswer) return false;
  int& cur = cursors_[i];
  cur = std::clamp(cur, 0, int(t.size()));
  t.insert(size_t(cur), 1, c);
  ++cur;
  return true;
}

bool ParticipantForm::click(float x, float y, const FormLayout& layout) {
  if (done_) return false;
  if (layout.submit.contains(x, y)) {
    move_focus(size());
    submit();
    return true;
  }
  for (int r = 0; r < int(layout.rows.size()) && r < size(); ++r) {
    const auto& row = layout.rows[size_t(r)];
    for (int o = 0; o < int(row.options.size()); ++o) {
      if (!row.options[size_t(o)].contains(x, y)) continue;
      move_focus(r);
      // A click on the picked option of an optional field takes the answer back.
      const bool clear = choices_[size_t(r)] == o && !fields_[size_t(r)].required;
      pick(r, clear ? -1 : o);
      return true;
    }
    if (row.input.contains(x, y) || row.label.contains(x, y)) {
      move_focus(r);
      return true;
    }
  }
  return false;
}

bool ParticipantForm::submit() {
  if (done_) return false;
  ++submit_attempts_;
  const nlohmann::json a = answers();
  const auto problems = check_demographics(a, fields_);
  if (problems.empty()) {
    done_ = true;
    stored_ = demographics_json(a, fields_);
    return true;
  }
  for (int i = 0; i < size(); ++i)
    if (fields_[size_t(i)].name == problems.front().field) {
      move_focus(i);
      break;
    }
  return false;
}

std::string form_label(const DemographicField& f) { return (f.label.empty() ? f.name : f.label) + (f.required ? " *" : ""); }

FormLayout form_layout(const ParticipantForm& form, int fb_w, int fb_h, float base_px,
                       const std::function<float(const std::string&, float)>& width,
                       const std::function<float(float)>& heading_height) {
  FormLayout l;
  const float W = float(fb_w), H = float(fb_h);
  const float margin = 0.06f * W;
  l.heading = {margin, 0.05f * H, W - 2 * margin, 0};
  l.heading.h = heading_height(l.heading.w);
  const float top = l.heading.y + l.heading.h + 0.04f * H, bottom = 0.95f * H;
  const int n = form.size();
  const float row_h = std::max(1.0f, std::min(2.4f * base_px, (bottom - top) / (float(n) + 1.5f)));
  const float px = std::min(base_px, row_h / 2.4f);
  l.text_px = px;
  float label_w = 0;
  for (const auto& f : form.fields()) label_w = std::max(label_w, width(form_label(f), px));
  label_w = std::clamp(label_w, 0.15f * W, 0.35f * W);
  const float input_x = margin + label_w + 1.0f * px;
  const float box_h = 1.7f * px;
  for (int i = 0; i < n; ++i) {
    const DemographicField& f = form.fields()[size_t(i)];
    FormLayout::Row row;
    const float y = top + float(i) * row_h, cy = y + row_h / 2;
    row.label = {margin, y, label_w, row_h};
    if (f.kind == FieldKind::choice) {
      float x = input_x;
      for (const auto& o : f.options) {
        const float w = width(o, px) + 1.4f * px;
        row.options.push_back({x, cy - box_h / 2, w, box_h});
        x += w + 0.5f * px;
      }
      row.input = {input_x, cy - box_h / 2, std::max(0.0f, x - 0.5f * px - input_x), box_h};
    } else {
      const float w = f.kind == FieldKind::number ? std::max(0.12f * W, width("0000000", px)) : 0.32f * W;
      row.input = {input_x, cy - box_h / 2, w, box_h};
    }
    const float ex = row.input.x + row.input.w + 1.0f * px;
    row.error = {ex, y, std::max(0.0f, W - margin - ex), row_h};
    l.rows.push_back(row);
  }
  const float sw = width(form.submit_label(), px) + 3.0f * px, sh = 1.9f * px;
  l.submit = {(W - sw) / 2, top + float(n) * row_h + 0.4f * row_h, sw, sh};
  return l;
}

}  // namespace plm::experiment
