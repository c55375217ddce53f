#pragma once
// The participant form shown in the window before the instructions: its
// state and its keyboard and mouse handling as plain logic (no OpenGL; the
// window front end feeds it keys, typed characters and clicks, and
// experiment/gl/screen_painter.h draws it from form_layout()).
//
// One row per configured field (experiment/demographics.h): a text or number
// box, or a row of options for a choice; a Continue button below. Keys:
// Tab / Down / Enter next field, Shift+Tab / Up previous; in a box the typed
// characters, Backspace, Delete, Left, Right, Home, End; on a choice Left /
// Right (or Space) move the selection, digits 1-9 pick an option; Enter on
// Continue submits. A click focuses a box, picks an option (a click on the
// picked option of an optional field clears it) or submits. A field's
// problem (check_demographic_field) is shown beside it once the participant
// has left the field or tried to continue; a form with a problem (a required
// field empty, a number out of range) does not continue.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/demographics.h"

namespace plm::experiment {

enum class FormKey { next, previous, enter, backspace, del, left, right, home, end, space };

struct FormRect {
  float x = 0, y = 0, w = 0, h = 0;  // framebuffer pixels, origin top-left
  bool contains(float px, float py) const { return px >= x && px < x + w && py >= y && py < y + h; }
};

// Where the form's parts go on a framebuffer of a given size.
struct FormLayout {
  float text_px = 0;   // font size of labels, values and errors
  FormRect heading;    // the form's heading text (texts.form)
  struct Row {
    FormRect label, input, error;   // input: the text box, or the span of the options
    std::vector<FormRect> options;  // choice: one box per option
  };
  std::vector<Row> rows;
  FormRect submit;
};

class ParticipantForm {
 public:
  explicit ParticipantForm(std::vector<DemographicField> fields, std::string submit_label = "Continue");

  const std::vector<DemographicField>& fields() const { return fields_; }
  const std::string& submit_label() const { return submit_label_; }
  int size() const { return int(fields_.size()); }
  // Focused row: 0..size()-1 a field, size() the Continue button.
  int focus() const { return focus_; }
  // A text or number field's text (UTF-8) and cursor (in characters).
  std::string text(int field) const;
  int cursor(int field) const { return cursors_[size_t(field)]; }
  // A choice field's picked option, -1 for none.
  int choice(int field) const { return choices_[size_t(field)]; }
  // The problem shown beside a field ("" for none).
  std::string error(int field) const;
  bool errors_visible() const;  // some field shows a problem
  bool done() const { return done_; }
  int submit_attempts() const { return submit_attempts_; }

  // The answers so far (field -> value; null where not answered; a number
  // field's unreadable text as the string typed).
  nlohmann::json answers() const;
  // After done(): session.demographics (demographics_json of the answers).
  const std::string& stored_json() const { return stored_; }

  // Input. Each returns true when the form changed (to redraw).
  bool key(FormKey k);
  bool type(char32_t c);  // a typed character (text input), not a control key
  bool click(float x, float y, const FormLayout& layout);
  // Checks every field: done() (and true) when none has a problem; else
  // every problem is shown and the focus goes to the first field with one.
  bool submit();

 private:
  bool is_box(int field) const { return fields_[size_t(field)].kind != FieldKind::choice; }
  nlohmann::json value(int field) const;
  void leave(int field);
  void move_focus(int to);
  bool pick(int field, int option);

  std::vector<DemographicField> fields_;
  std::string submit_label_;
  std::vector<std::u32string> texts_;
  std::vector<int> cursors_, choices_;
  std::vector<bool> touched_;  // left at least once: its problem is shown
  int focus_ = 0;
  bool done_ = false;
  int submit_attempts_ = 0;
  std::string stored_;
};

// The form's layout on a framebuffer of fb_w x fb_h pixels. `width(text,
// px)` measures a line of text at font size px; `heading_height(px_wide)`
// the heading block's height when wrapped to that width. Rows shrink (and
// the font with them) when many fields must fit.
FormLayout form_layout(const ParticipantForm& form, int fb_w, int fb_h, float base_text_px,
                       const std::function<float(const std::string&, float)>& width,
                       const std::function<float(float)>& heading_height);

// The label as the form shows it: "Age (years) *" for a required field.
std::string form_label(const DemographicField& f);

}  // namespace plm::experiment
