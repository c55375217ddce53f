// Screen texts without a window: markup, wrapping, UTF-8, text files, and the
// study configuration's text files (resolved against its folder, refused when
// missing or not UTF-8).
#include "experiment/screen_text.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "experiment/study_config.h"
#include "process.h"
#include "schema/session_db.h"
#include "temp_dir.h"

using namespace plm::experiment;
namespace fs = std::filesystem;

namespace {

using plm_test::TempDir;

}  // namespace

TEST(ScreenText, MarkupHeadingsBoldAndEscapes) {
  const auto lines = parse_markup("# Pokyny\n## Část 2\nKlikněte na **dva** chodce.\n\n\\# not a heading\n"
                                  "a \\*\\* b ** open");
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0].size, kHeadingSize);
  EXPECT_EQ(lines[0].runs, (std::vector<TextRun>{{"Pokyny", true}}));
  EXPECT_EQ(lines[1].size, kSubheadingSize);
  EXPECT_EQ(plain_text(lines[1]), "Část 2");
  EXPECT_EQ(lines[2].size, 1.0);
  EXPECT_EQ(lines[2].runs, (std::vector<TextRun>{{"Klikněte na ", false}, {"dva", true}, {" chodce.", false}}));
  EXPECT_TRUE(lines[3].runs.empty());  // empty lines are kept
  EXPECT_EQ(lines[4].runs, (std::vector<TextRun>{{"# not a heading", false}}));
  // Escaped and unclosed marks are text.
  EXPECT_EQ(lines[5].runs, (std::vector<TextRun>{{"a ** b ** open", false}}));
}

TEST(ScreenText, WrapsAtSpacesKeepingWeightAndSize) {
  // One unit per byte.
  auto width = [](const std::string& s, bool, double size) { return double(s.size()) * size; };
  const auto lines = wrap_lines(parse_markup("aaa **bbb ccc** ddd\nshort"), 8, width);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].runs, (std::vector<TextRun>{{"aaa ", false}, {"bbb", true}}));
  EXPECT_EQ(lines[1].runs, (std::vector<TextRun>{{"ccc ", true}, {"ddd", false}}));  // a joining space takes the weight before it
  EXPECT_EQ(plain_text(lines[2]), "short");
  // A heading is wrapped at its own size; a word wider than the line stays whole.
  const auto h = wrap_lines(parse_markup("# ab cd\nabcdefghijkl"), 4, width);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(plain_text(h[0]), "ab");
  EXPECT_EQ(h[1].size, kHeadingSize);
  EXPECT_EQ(plain_text(h[2]), "abcdefghijkl");
}

TEST(ScreenText, Utf8ValidationAndCodePoints) {
  EXPECT_EQ(first_invalid_utf8("Příliš žluťoučký kůň, Straße, äöü"), std::string::npos);
  EXPECT_EQ(first_invalid_utf8("ab\xC3"), 2u);             // truncated
  EXPECT_EQ(first_invalid_utf8("a\xC0\xAF"), 1u);          // overlong '/'
  EXPECT_EQ(first_invalid_utf8("\xED\xA0\x80"), 0u);       // a surrogate
  EXPECT_EQ(first_invalid_utf8("x\xF4\x90\x80\x80"), 1u);  // above U+10FFFF
  EXPECT_EQ(first_invalid_utf8("caf\xE9"), 3u);            // Latin-1
  const std::u32string cps = decode_utf8("řß€😀");
  EXPECT_EQ(cps, (std::u32string{U'ř', U'ß', U'€', U'😀'}));
  EXPECT_EQ(encode_utf8(cps), "řß€😀");
}

TEST(ScreenText, ReadsUtf8FilesAndRefusesOthers) {
  TempDir t;
  auto ok = read_screen_text(t.write("a.txt", "\xEF\xBB\xBF# Anleitung\r\nGrüße\r\n"));
  ASSERT_TRUE(ok.ok()) << ok.error().to_string();
  EXPECT_EQ(*ok, "# Anleitung\nGrüße");
  auto latin1 = read_screen_text(t.write("b.txt", "ok\nGr\xFC\xDF" "e\n"));
  ASSERT_FALSE(latin1.ok());
  EXPECT_EQ(latin1.error().where, "line 2, byte 3");
  EXPECT_NE(latin1.error().message.find("not valid UTF-8"), std::string::npos);
  auto missing = read_screen_text((t.dir / "none.txt").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().to_string().find("none.txt: no such text file"), std::string::npos);
  EXPECT_FALSE(read_screen_text(t.write("c.txt", "bell\a")).ok());
}

TEST(ScreenText, PlaceholdersAreReplacedOthersKept) {
  EXPECT_EQ(replace_placeholders("{done} of {total} {unknown} {", {{"done", "3"}, {"total", "9"}}),
            "3 of 9 {unknown} {");
}

TEST(ScreenText, StudyConfigReadsTextFilesRelativeToItsFolder) {
  TempDir t;
  t.write("texts/instr.txt", "# Pokyny\nVyberte dva chodce, kteří jdou nejpodobněji.\n");
  t.write("texts/pause.txt", "# Pause\nKurze Pause. Weiter mit einer beliebigen Taste.");
  t.write("debrief.txt", "Děkujeme!");
  const std::string study = t.write("study/../study.json", R"({"break_every_trials": 3, "end_screen_s": 30,
    "texts": {"instructions_file": "texts/instr.txt", "break_file": "texts/pause.txt", "end_file": "debrief.txt",
              "practice": "Zkušební kola: {remaining}"}})");
  auto c = load_study_config(study);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_EQ(c->texts.instructions, "# Pokyny\nVyberte dva chodce, kteří jdou nejpodobněji.");
  EXPECT_EQ(c->texts.break_text, "# Pause\nKurze Pause. Weiter mit einer beliebigen Taste.");
  EXPECT_EQ(c->texts.end, "Děkujeme!");
  EXPECT_EQ(c->texts.practice, "Zkušební kola: {remaining}");
  EXPECT_EQ(c->break_every_trials, 3);
  EXPECT_EQ(c->end_screen_s, 30);
  // The recorded configuration holds the texts themselves and the file names
  // as given: read back (resume, replay) it needs no file.
  fs::remove(t.dir / "texts/instr.txt");
  auto again = study_config_from_json(to_json(*c), "recorded");
  ASSERT_TRUE(again.ok()) << again.error().to_string();
  EXPECT_EQ(again->texts.instructions, c->texts.instructions);
  EXPECT_EQ(again->texts.instructions_file, "texts/instr.txt");
  // Now missing: an error naming the file and the key.
  auto gone = load_study_config(study);
  ASSERT_FALSE(gone.ok());
  EXPECT_EQ(gone.error().file, (t.dir / "texts/instr.txt").string());
  EXPECT_NE(gone.error().message.find("texts.instructions_file"), std::string::npos) << gone.error().to_string();
  // Not UTF-8.
  t.write("texts/instr.txt", "Anleitung f\xFCr Sie");
  auto latin1 = load_study_config(study);
  ASSERT_FALSE(latin1.ok());
  EXPECT_NE(latin1.error().to_string().find("instr.txt:line 1, byte 12: not valid UTF-8"), std::string::npos)
      << latin1.error().to_string();
  // A file key must name a file.
  auto wrong = study_config_from_json(nlohmann::json::parse(R"({"texts": {"end_file": 3}})"), "s.json");
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().to_string(), "s.json:key texts.end_file: expected a file name or null");
}

// The executable: a study file naming a text file that is missing or not
// UTF-8 is refused before anything is created (exit 2, one line naming the file).
TEST(ScreenText, PlmExperimentRefusesABadTextFileBeforeAnyWindow) {
  TempDir t;
  t.write("latin1.txt", "Gr\xFC\xDF" "e");
  for (const std::string& file : {std::string("missing.txt"), std::string("latin1.txt")}) {
    const std::string study = t.write("study.json", R"({"texts": {"break_file": ")" + file + R"("}})");
    const std::string db = (t.dir / "s.sqlite").string();
    const std::string out = (t.dir / "out").string(), err = (t.dir / "err").string();
    // No DISPLAY: were a window tried, the error would be about the display.
    proc::Options o;
    o.unset_env = {"DISPLAY", "WAYLAND_DISPLAY"};
    const pid_t pid = proc::spawn(PLM_BINARY_DIR "/experiment/plm-experiment",
                                  {"--participant", "P", "--db", db, "--config", study}, out, err, o);
    EXPECT_EQ(proc::wait_exit(pid), 2);
    std::ifstream in(err);
    std::string line, rest;
    std::getline(in, line);
    EXPECT_FALSE(std::getline(in, rest)) << "more than one line: " << rest;
    EXPECT_EQ(line.rfind((t.dir / file).string() + (file == "missing.txt" ? ": no such text file" : ":line 1, byte 3: not valid UTF-8"), 0), 0u)
        << line;
    EXPECT_NE(line.find("texts.break_file"), std::string::npos) << line;
    EXPECT_FALSE(fs::exists(db));
  }
}
