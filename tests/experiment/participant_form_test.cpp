// The participant form's logic without a window: keys, typed characters and
// clicks on its layout, the problems shown beside fields, and what it stores.
#include "experiment/participant_form.h"

#include <gtest/gtest.h>

using namespace plm::experiment;

namespace {

std::vector<DemographicField> fields() {
  DemographicField name{"town", "Town", FieldKind::text, 0, 0, {}, true};
  name.min = -std::numeric_limits<double>::infinity(), name.max = std::numeric_limits<double>::infinity();
  DemographicField age{"age", "Age", FieldKind::number, 18, 99, {}, true};
  DemographicField hand{"hand", "Handedness", FieldKind::choice, 0, 0, {"left", "right", "both"}, false};
  hand.min = name.min, hand.max = name.max;
  return {name, age, hand};
}

// Fake metrics: every byte 10 px wide at 20 px, headings 60 px tall.
FormLayout layout(const ParticipantForm& f) {
  return form_layout(
      f, 1000, 600, 20, [](const std::string& s, float px) { return float(s.size()) * px / 2; },
      [](float) { return 60.0f; });
}

void type(ParticipantForm& f, const std::u32string& s) {
  for (char32_t c : s) f.type(c);
}

float cx(const FormRect& r) { return r.x + r.w / 2; }
float cy(const FormRect& r) { return r.y + r.h / 2; }

}  // namespace

TEST(ParticipantForm, KeyboardFillsTheFormAndStoresTheAnswers) {
  ParticipantForm f(fields());
  EXPECT_EQ(f.focus(), 0);
  type(f, U"Brno-Žabovřesky");
  f.key(FormKey::home);
  f.key(FormKey::del);
  f.type(U'b');
  EXPECT_EQ(f.text(0), "brno-Žabovřesky");
  f.key(FormKey::end);
  for (int i = 0; i < 11; ++i) f.key(FormKey::backspace);  // removes characters, not bytes
  EXPECT_EQ(f.text(0), "brno");
  f.key(FormKey::next);
  type(f, U"3x4");  // letters do not go into a number
  EXPECT_EQ(f.text(1), "34");
  f.key(FormKey::enter);  // next field
  EXPECT_EQ(f.focus(), 2);
  f.key(FormKey::right);
  f.key(FormKey::right);
  EXPECT_EQ(f.choice(2), 1);
  f.type(U'3');  // digits pick an option
  EXPECT_EQ(f.choice(2), 2);
  f.key(FormKey::left);
  f.key(FormKey::next);
  EXPECT_EQ(f.focus(), 3);  // the Continue button
  f.key(FormKey::enter);
  ASSERT_TRUE(f.done());
  EXPECT_EQ(f.stored_json(), R"({"town":"brno","age":34,"hand":"right"})");
}

TEST(ParticipantForm, RequiredEmptyAndOutOfRangeAreRefusedAndShownBesideTheField) {
  ParticipantForm f(fields());
  // Moving through an empty form shows nothing yet.
  f.key(FormKey::next);
  EXPECT_EQ(f.error(0), "");
  type(f, U"7");
  f.key(FormKey::next);  // leaving the field shows its problem
  EXPECT_EQ(f.error(1), "expected a number in [18, 99]");
  EXPECT_EQ(f.error(0), "");  // required, but only pointed out on continuing
  f.key(FormKey::next);
  f.key(FormKey::enter);  // Continue
  EXPECT_FALSE(f.done());
  EXPECT_EQ(f.submit_attempts(), 1);
  EXPECT_EQ(f.error(0), "required");
  EXPECT_EQ(f.error(1), "expected a number in [18, 99]");
  EXPECT_EQ(f.error(2), "");  // optional
  EXPECT_EQ(f.focus(), 0);    // the first field with a problem
  type(f, U"Wien");
  EXPECT_EQ(f.error(0), "");  // fixed as typed
  f.key(FormKey::next);
  f.key(FormKey::backspace);
  type(f, U"1,5e");  // "1,5" is a number (comma as decimal point), still out of range
  EXPECT_EQ(f.error(1), "expected a number in [18, 99]");
  EXPECT_FALSE(f.submit());
  for (int i = 0; i < 3; ++i) f.key(FormKey::backspace);
  type(f, U"120");
  EXPECT_FALSE(f.submit() && f.done());
  for (int i = 0; i < 3; ++i) f.key(FormKey::backspace);
  type(f, U"18");
  EXPECT_TRUE(f.submit());
  ASSERT_TRUE(f.done());
  EXPECT_EQ(f.stored_json(), R"({"town":"Wien","age":18,"hand":null})");
  EXPECT_FALSE(f.type(U'x'));  // a done form takes no more input
}

TEST(ParticipantForm, MouseFocusesBoxesPicksOptionsAndContinues) {
  ParticipantForm f(fields());
  const FormLayout l = layout(f);
  ASSERT_EQ(l.rows.size(), 3u);
  ASSERT_EQ(l.rows[2].options.size(), 3u);
  // Rows are stacked, options side by side, errors to the right of the inputs.
  EXPECT_LT(l.rows[0].input.y, l.rows[1].input.y);
  EXPECT_LT(l.rows[2].options[0].x + l.rows[2].options[0].w, l.rows[2].options[1].x);
  EXPECT_GE(l.rows[1].error.x, l.rows[1].input.x + l.rows[1].input.w);
  EXPECT_GT(l.submit.y, l.rows[2].input.y);
  EXPECT_GT(l.rows[0].input.y, 60);  // below the heading

  EXPECT_TRUE(f.click(cx(l.rows[1].input), cy(l.rows[1].input), l));
  EXPECT_EQ(f.focus(), 1);
  type(f, U"40");
  f.click(cx(l.rows[2].options[0]), cy(l.rows[2].options[0]), l);
  EXPECT_EQ(f.choice(2), 0);
  f.click(cx(l.rows[2].options[0]), cy(l.rows[2].options[0]), l);  // again: taken back (optional field)
  EXPECT_EQ(f.choice(2), -1);
  f.click(cx(l.rows[2].options[2]), cy(l.rows[2].options[2]), l);
  EXPECT_FALSE(f.click(5, 5, l));  // outside every control
  f.click(cx(l.submit), cy(l.submit), l);
  EXPECT_FALSE(f.done());  // the town is required
  EXPECT_EQ(f.error(0), "required");
  f.click(cx(l.rows[0].input), cy(l.rows[0].input), l);
  type(f, U"Plzeň");
  f.click(cx(l.submit), cy(l.submit), l);
  ASSERT_TRUE(f.done());
  EXPECT_EQ(f.stored_json(), R"({"town":"Plzeň","age":40,"hand":"both"})");
}

TEST(ParticipantForm, ManyFieldsShrinkToFitAndDefaultsLabelRequiredFields) {
  std::vector<DemographicField> many;
  for (int i = 0; i < 12; ++i) many.push_back(fields()[size_t(i % 3)]), many.back().name += std::to_string(i);
  ParticipantForm f(many);
  const FormLayout l = layout(f);
  EXPECT_LT(l.text_px, 20);
  EXPECT_LE(l.submit.y + l.submit.h, 600);
  EXPECT_EQ(form_label(fields()[0]), "Town *");
  EXPECT_EQ(form_label(fields()[2]), "Handedness");
  // The default fields (age, gender, handedness, vision) make a form that can be left empty.
  ParticipantForm d(default_demographic_fields());
  EXPECT_TRUE(d.submit());
  EXPECT_EQ(d.stored_json(), R"({"age":null,"gender":null,"handedness":null,"vision":null})");
}
