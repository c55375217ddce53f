// Demographics: the configured fields, the check of an answer set, and a
// headless session taking the answers from --demographics or the observer
// file into session.demographics; every broken input is exit 2 with one line.
#include "experiment/demographics.h"

#include <gtest/gtest.h>

#include "experiment/study_config.h"
#include "lab_helpers.h"

using namespace plm::experiment;
using nlohmann::json;

namespace {

std::string config_error(const std::string& text) {
  auto r = study_config_from_json(json::parse(text), "study.json");
  return r.ok() ? "ok" : r.error().to_string();
}

std::string answers_error(const std::string& text, const std::vector<DemographicField>& f = default_demographic_fields()) {
  auto r = validated_demographics(json::parse(text), f, "demo.json");
  return r.ok() ? "ok" : r.error().to_string();
}

std::string stored(const std::string& db) {
  auto d = plm::schema::SessionDb::open_read_only(db);
  EXPECT_TRUE(d.ok()) << d.error().to_string();
  return d ? d->session()->demographics_json : "";
}

}  // namespace

TEST(Demographics, DefaultFieldsAndWriteConfigShowsThem) {
  const auto f = default_demographic_fields();
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0].name, "age");
  EXPECT_EQ(f[0].kind, FieldKind::number);
  EXPECT_EQ(f[0].min, 18);
  EXPECT_EQ(f[0].max, 120);
  EXPECT_EQ(f[1].name, "gender");
  EXPECT_EQ(f[2].options, (std::vector<std::string>{"left", "right", "ambidextrous"}));
  EXPECT_EQ(f[3].options, (std::vector<std::string>{"normal", "corrected-to-normal", "other"}));
  for (const auto& x : f) EXPECT_FALSE(x.required) << x.name;
  EXPECT_EQ(StudyConfig{}.demographics.size(), 4u);

  lab::TempDir t;
  lab::Exec r = lab::experiment(t, {"--write-config", t.file("study.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(lab::slurp(t.file("study.json")));
  ASSERT_TRUE(j.contains("demographics"));
  EXPECT_EQ(j["demographics"][0], json::parse(R"j({"name": "age", "label": "Age (years)", "kind": "number",
      "min": 18, "max": 120, "required": false})j"));
  EXPECT_EQ(j["demographics"][2]["options"], json::parse(R"(["left", "right", "ambidextrous"])"));
  EXPECT_EQ(j["counterbalancing"], json::parse(R"({"scheme": "none", "participants": [], "participant_count": 0})"));
  EXPECT_EQ(j["session_csv"], true);
  // What --write-config writes loads back as it was.
  auto back = load_study_config(t.file("study.json"));
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(to_json(*back), j);
}

TEST(Demographics, FieldSpecsRoundTripAndErrorsNameTheKey) {
  auto c = study_config_from_json(json::parse(R"({"demographics": [
      {"name": "age", "kind": "number", "min": 0, "max": 99, "required": true},
      {"name": "language", "label": "Mother tongue"},
      {"name": "session_time", "kind": "choice", "options": ["morning", "afternoon"]}]})"), "study.json");
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  ASSERT_EQ(c->demographics.size(), 3u);
  EXPECT_TRUE(c->demographics[0].required);
  EXPECT_EQ(c->demographics[1].kind, FieldKind::text);
  EXPECT_EQ(c->demographics[1].label, "Mother tongue");
  EXPECT_EQ(c->demographics[2].label, "session_time");  // the name when no label
  EXPECT_EQ(to_json(*study_config_from_json(to_json(*c), "x")), to_json(*c));
  EXPECT_TRUE(study_config_from_json(json::parse(R"({"demographics": []})"), "s")->demographics.empty());

  EXPECT_EQ(config_error(R"({"demographics": {}})"), "study.json:key demographics: expected an array of objects, found an object");
  EXPECT_EQ(config_error(R"({"demographics": [{"label": "Age"}]})"), "study.json:key demographics[0].name: missing");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "1st"}]})"),
            "study.json:key demographics[0].name: expected a letter followed by letters, digits or '_' (at most 64), found \"1st\"");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a"}, {"name": "a"}]})"),
            "study.json:key demographics[1].name: field \"a\" is asked twice");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "kind": "date"}]})"),
            "study.json:key demographics[0].kind: expected \"text\", \"number\" or \"choice\"");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "kind": "choice"}]})"),
            "study.json:key demographics[0].options: missing");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "kind": "choice", "options": []}]})"),
            "study.json:key demographics[0].options: expected at least one option");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "kind": "choice", "options": ["x", "x"]}]})"),
            "study.json:key demographics[0].options[1]: option \"x\" repeats");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "options": ["x"]}]})"),
            "study.json:key demographics[0].options: only for kind \"choice\"");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "kind": "choice", "options": ["x"], "min": 1}]})"),
            "study.json:key demographics[0].min: only for kind \"number\"");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "kind": "number", "min": 5, "max": 1}]})"),
            "study.json:key demographics[0].max: must not be below min (5)");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "required": "yes"}]})"),
            "study.json:key demographics[0].required: expected true or false, found the string \"yes\"");
  EXPECT_EQ(config_error(R"({"demographics": [{"name": "a", "optional": true}]})"),
            "study.json:key demographics[0].optional: unknown key");
}

TEST(Demographics, AnswersAreCheckedFieldByField) {
  auto fields = default_demographic_fields();
  fields[0].required = true;
  EXPECT_EQ(answers_error(R"({"age": 34, "gender": "female", "handedness": "left", "vision": "normal"})", fields), "ok");
  EXPECT_EQ(answers_error(R"({"age": 18.5})", fields), "ok");  // the others are optional
  EXPECT_EQ(answers_error(R"({"gender": "male"})", fields), "demo.json:key age: required: no answer given");
  EXPECT_EQ(answers_error(R"({"age": null})", fields), "demo.json:key age: required: no answer given");
  EXPECT_EQ(answers_error(R"({"age": 7})", fields), "demo.json:key age: expected a number in [18, 120], found 7");
  EXPECT_EQ(answers_error(R"({"age": "34"})", fields),
            "demo.json:key age: expected a number, found the string \"34\"");
  EXPECT_EQ(answers_error(R"({"age": 30, "handedness": "Left"})", fields),
            "demo.json:key handedness: expected one of \"left\", \"right\", \"ambidextrous\", found the string \"Left\"");
  EXPECT_EQ(answers_error(R"({"age": 30, "eyes": "blue"})", fields),
            "demo.json:key eyes: unknown field (the study asks \"age\", \"gender\", \"handedness\", \"vision\")");
  EXPECT_EQ(answers_error("[1, 2]"), "demo.json: expected a JSON object of answers (field: value), found an array");
  EXPECT_EQ(answers_error(R"({"x": 1})", {}), "demo.json:key x: unknown field (the study asks no demographics)");
  const std::vector<DemographicField> text = {{"notes", "Notes", FieldKind::text, 0, 0, {}, false}};
  EXPECT_EQ(answers_error(R"({"notes": 3})", text), "demo.json:key notes: expected text (a string), found 3");
  EXPECT_EQ(answers_error(json({{"notes", std::string(600, 'x')}}).dump(), text),
            "demo.json:key notes: expected at most 500 bytes of text");
  // For the form: every problem at once, each naming its field.
  const auto all = check_demographics(json::parse(R"({"age": 5, "gender": "cat", "x": 1})"), fields);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].field, "age");
  EXPECT_EQ(all[1].field, "gender");
  EXPECT_EQ(all[2].field, "x");
  EXPECT_EQ(check_demographic_field(fields[1], json("")), "");  // an empty input is no answer
  EXPECT_EQ(check_demographic_field(fields[0], json("  ")), "required: no answer given");
}

TEST(Demographics, StoredAsEveryFieldInTheConfiguredOrder) {
  const auto f = default_demographic_fields();
  EXPECT_EQ(demographics_json(json::parse(R"({"vision": "normal", "age": 41, "gender": ""})"), f),
            R"({"age":41,"gender":null,"handedness":null,"vision":"normal"})");
  const std::vector<DemographicField> text = {{"name_de", "Name", FieldKind::text, 0, 0, {}, false}};
  EXPECT_EQ(demographics_json(json::parse(R"({"name_de": "Jürgen Šťastný"})"), text), R"({"name_de":"Jürgen Šťastný"})");
}

// A headless session: answers from --demographics, else from the observer
// file; the file wins over the observer. Stored in session.demographics and
// checked against the fields of the study's configuration.
TEST(Demographics, HeadlessSessionStoresTheAnswers) {
  lab::TempDir t;
  const std::string study = t.write("study.json", R"({"trials": 2, "demographics": [
      {"name": "age", "kind": "number", "min": 18, "max": 99, "required": true},
      {"name": "handedness", "kind": "choice", "options": ["left", "right"]},
      {"name": "comment"}]})");
  const std::string obs = lab::punctual_observer(t, R"("demographics": {"age": 27, "handedness": "left"})");
  const std::string file = t.write("p1-demographics.json", R"({"age": 63, "comment": "glasses, \"thin\" frame"})");
  lab::Exec a = lab::experiment(t, {"--participant", "P1", "--db", t.file("a.sqlite"), "--config", study, "--headless",
                                    "--simulate", obs});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(stored(t.file("a.sqlite")), R"({"age":27,"handedness":"left","comment":null})");
  lab::Exec b = lab::experiment(t, {"--participant", "P1", "--db", t.file("b.sqlite"), "--config", study, "--headless",
                                    "--simulate", obs, "--demographics", file});
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(stored(t.file("b.sqlite")), R"({"age":63,"handedness":null,"comment":"glasses, \"thin\" frame"})");
  // Without answers a simulated session records none (NULL), whatever is required.
  lab::Exec c = lab::experiment(t, {"--participant", "P1", "--db", t.file("c.sqlite"), "--config", study, "--headless",
                                    "--simulate", lab::punctual_observer(t)});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(stored(t.file("c.sqlite")), "");
  // A replay keeps the recorded answers.
  lab::Exec r = lab::experiment(t, {"--db", t.file("r.sqlite"), "--headless", "--replay", t.file("b.sqlite")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(stored(t.file("r.sqlite")), stored(t.file("b.sqlite")));
  // A resumed session keeps its answers: new ones are refused, not dropped.
  lab::Exec again = lab::experiment(t, {"--db", t.file("a.sqlite"), "--headless", "--simulate", obs, "--resume",
                                        "--demographics", file});
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(again.err, "--demographics: only for a new session (a resumed session keeps the answers it recorded)\n");
}

TEST(Demographics, BrokenAnswersExitTwoWithOneLineAndNoDatabase) {
  lab::TempDir t;
  const std::string study = t.write("study.json", R"({"trials": 2, "demographics": [
      {"name": "age", "kind": "number", "min": 18, "max": 99, "required": true},
      {"name": "vision", "kind": "choice", "options": ["normal", "corrected"]}]})");
  const std::string obs = lab::punctual_observer(t);
  struct Case {
    std::string name, file_text, expect;  // file_text: a --demographics file ("" = none)
    std::string observer_extra = "";
  };
  const std::vector<Case> cases = {
      {"not json", "{\"age\": 30,\n \"vision\": }", "d.json:line 2"},
      {"not an object", "[30]", "d.json: expected a JSON object of answers (field: value), found an array"},
      {"out of range", R"({"age": 130})", "d.json:key age: expected a number in [18, 99], found 130"},
      {"not an option", R"({"age": 30, "vision": "poor"})", "d.json:key vision: expected one of \"normal\", \"corrected\""},
      {"unknown field", R"({"age": 30, "hand": "left"})", "d.json:key hand: unknown field"},
      {"required", R"({"vision": "normal"})", "d.json:key age: required: no answer given"},
      {"observer value", "", "observer.json:key demographics.age: expected a number, found the string \"old\"",
       R"("demographics": {"age": "old"})"},
      {"observer type", "", "observer.json:key demographics: expected an object of answers", R"("demographics": [1])"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"--participant", "P", "--db", t.file("x.sqlite"), "--config", study, "--headless"};
    const std::string o = c.observer_extra.empty()
                              ? obs
                              : t.write("observer.json", R"({"truth": {"kind": "style"}, )" + c.observer_extra + "}");
    args.insert(args.end(), {"--simulate", o});
    if (!c.file_text.empty()) args.insert(args.end(), {"--demographics", t.write("d.json", c.file_text)});
    lab::Exec r = lab::experiment(t, args);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_EQ(lab::lines(r.err), 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(t.file("x.sqlite"))) << c.name;
  }
  // A missing file, and a folder.
  for (const std::string& bad : {t.file("missing.json"), t.dir.string()}) {
    lab::Exec r = lab::experiment(t, {"--participant", "P", "--db", t.file("x.sqlite"), "--config", study, "--headless",
                                      "--simulate", obs, "--demographics", bad});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_EQ(lab::lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind(bad, 0), 0u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(t.file("x.sqlite")));
  }
  // A broken field spec in the study configuration.
  const std::string bad_study = t.write("bad-study.json", R"({"demographics": [{"name": "age", "kind": "number", "options": ["a"]}]})");
  lab::Exec r = lab::experiment(t, {"--participant", "P", "--db", t.file("x.sqlite"), "--config", bad_study,
                                    "--headless", "--simulate", obs});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, bad_study + ":key demographics[0].options: only for kind \"choice\"\n");
}
