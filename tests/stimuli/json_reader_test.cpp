// The shared strict JSON reader: file errors, syntax errors with their place,
// types, ranges, required and unknown keys, nested key paths.
#include "stimuli/json_reader.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include "temp_dir.h"

namespace plm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using Scratch = plm_test::TempDir;  // a fresh folder, removed after the test

TEST(ReadJsonFile, NamesWhatIsWrongWithTheFile) {
  Scratch s;
  auto missing = read_json_file((s.dir / "nope.json").string(), "manifest");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "no such manifest");
  auto dir = read_json_file(s.dir.string(), "manifest");
  ASSERT_FALSE(dir.ok());
  EXPECT_EQ(dir.error().message, "a directory, expected a manifest");
  // A FIFO would block a reader forever: refused before opening.
  const std::string fifo = (s.dir / "pipe.json").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto pipe = read_json_file(fifo, "manifest");
  ASSERT_FALSE(pipe.ok());
  EXPECT_EQ(pipe.error().message, "a FIFO (named pipe), expected a manifest");
  auto big = read_json_file(s.write("big.json", std::string(4 << 20, ' ') + "{}"), "manifest", 1 << 20);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("larger than the 1 MiB"), std::string::npos) << big.error().message;
}

TEST(ReadJsonFile, SyntaxErrorsGiveLineAndColumn) {
  Scratch s;
  auto r = read_json_file(s.write("bad.json", "{\n  \"a\": 1,\n  \"b\": tru\n}"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where.rfind("line 3, column ", 0), 0u) << r.error().where;
  EXPECT_EQ(r.error().message.rfind("not valid JSON: syntax error", 0), 0u) << r.error().message;
  // Control bytes in the echoed text are escaped, never printed raw.
  auto nul = read_json_file(s.write("nul.json", std::string("{\"a\": \x01\x02}")));
  ASSERT_FALSE(nul.ok());
  for (char c : nul.error().to_string()) EXPECT_TRUE(c == '\t' || (unsigned char)c >= 0x20) << int(c);
}

TEST(ReadJsonFile, AcceptsAByteOrderMarkAndDeepNestingDoesNotCrash) {
  Scratch s;
  auto bom = read_json_file(s.write("bom.json", "\xEF\xBB\xBF{\"a\": 1}"));
  ASSERT_TRUE(bom.ok()) << bom.error().to_string();
  EXPECT_EQ((*bom)["a"], 1);
  // A hostile file of 200000 nested arrays: parsed or refused, never a stack overflow.
  auto deep = read_json_file(s.write("deep.json", std::string(200000, '[') + std::string(200000, ']')));
  EXPECT_TRUE(deep.ok() || !deep.error().message.empty());
}

// Documents of 256 KiB and more go through simdjson (stimulus sets); the
// value must be the one nlohmann's parser builds, type by type.
std::string large_document(const std::string& tail) {
  return "{\n \"ints\": [0, 7, -7, 9223372036854775807, -9223372036854775808, 9223372036854775808,"
         " 18446744073709551615, 123456789012345678901234567890],\n"
         " \"doubles\": [0.1, -0.0, 1e-300, 6.02214076e23, 2.5E+3, -1.5e-7, 1.0],\n"
         " \"strings\": [\"\", \"caf\\u00e9\", \"\\ud83d\\ude00\", \"a\\nb\\t\\\"q\\\"\\\\\", \"\xC3\xA9\"],\n"
         " \"z_first\": {\"b\": true, \"a\": false, \"n\": null, \"nested\": [[], {}, [[1]]]},\n"
         " \"dup\": 1, \"dup\": 2,\n"
         " \"frames\": \"" + std::string(300000, 'Q') + "\"" + tail + "\n}";
}

TEST(ReadJsonFile, LargeDocumentsParseToTheValueNlohmannBuilds) {
  Scratch s;
  const std::string text = large_document("");
  ASSERT_GE(text.size(), size_t(1) << 18);
  const std::string path = s.write("large.json", text);
  auto got = read_json_file(path);
  ASSERT_TRUE(got.ok()) << got.error().to_string();
  const json want = json::parse(text);
  EXPECT_EQ(got->dump(), want.dump());
  // Same number types (dump writes 7 for unsigned and signed alike).
  for (size_t i = 0; i < want["ints"].size(); ++i) {
    EXPECT_EQ((*got)["ints"][i].type(), want["ints"][i].type()) << i;
    EXPECT_EQ((*got)["ints"][i].is_number_unsigned(), want["ints"][i].is_number_unsigned()) << i;
  }
  EXPECT_TRUE((*got)["ints"][1].is_number_unsigned());
  EXPECT_TRUE((*got)["doubles"][6].is_number_float());
  EXPECT_EQ((*got)["dup"], 2);
  // The ordered variant keeps the file's key order.
  auto ordered = read_ordered_json_file(path);
  ASSERT_TRUE(ordered.ok());
  EXPECT_EQ(ordered->dump(), nlohmann::ordered_json::parse(text).dump());
  EXPECT_EQ(ordered->begin().key(), "ints");
}

TEST(ReadJsonFile, LargeDocumentsSimdjsonTakesWholeParseToTheSameValue) {
  // Without the integer beyond 64 bits (which simdjson refuses, so that the
  // document above is parsed again by nlohmann), simdjson builds the whole
  // value, in place in the file's text: the same value and number types.
  Scratch s;
  std::string text = large_document("");
  const std::string big = ", 123456789012345678901234567890";
  text.erase(text.find(big), big.size());
  auto got = read_json_file(s.write("large-fast.json", text));
  ASSERT_TRUE(got.ok()) << got.error().to_string();
  const json want = json::parse(text);
  EXPECT_EQ(got->dump(), want.dump());
  for (size_t i = 0; i < want["ints"].size(); ++i)
    EXPECT_EQ((*got)["ints"][i].is_number_unsigned(), want["ints"][i].is_number_unsigned()) << i;
  EXPECT_EQ((*got)["dup"], 2);
  EXPECT_EQ((*got)["frames"].get_ref<const std::string&>().size(), 300000u);
  // The same text given as a string (no padding past its end: simdjson copies it).
  auto from_text = plm::parse_json_text(text, "text.json");
  ASSERT_TRUE(from_text.ok()) << from_text.error().to_string();
  EXPECT_EQ(from_text->dump(), want.dump());
}

TEST(ReadJsonFile, LargeMalformedDocumentsGiveLineAndColumn) {
  Scratch s;
  auto bad = read_json_file(s.write("bad.json", large_document(",\n \"x\": tru")));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where.rfind("line 8, column ", 0), 0u) << bad.error().where;
  EXPECT_EQ(bad.error().message.rfind("not valid JSON: syntax error", 0), 0u) << bad.error().message;
  auto bom = read_json_file(s.write("bom.json", "\xEF\xBB\xBF" + large_document("")));
  ASSERT_TRUE(bom.ok()) << bom.error().to_string();
  EXPECT_EQ((*bom)["dup"], 2);
  auto invalid_utf8 = read_json_file(s.write("utf8.json", large_document(", \"bad\": \"\xC3\x28\"")));
  ASSERT_FALSE(invalid_utf8.ok());
  EXPECT_EQ(invalid_utf8.error().where.rfind("line 7, column 3000", 0), 0u) << invalid_utf8.error().where;
}

TEST(JsonObjectReader, ReadsTypedValuesAndNamesTheKeyOfAWrongOne) {
  const json j = json::parse(R"({"n": 2.5, "i": 7, "s": "x", "b": true, "list": ["p", "q"], "v": [1, 2]})");
  JsonObjectReader r(j, "f.json");
  double n = 0;
  int i = 0;
  std::string str;
  bool b = false;
  std::vector<std::string> list;
  std::vector<double> v;
  r.number("n", n, 0, 10);
  r.integer("i", i, 0, 10);
  r.string("s", str);
  r.boolean("b", b);
  r.strings("list", list);
  r.numbers("v", v);
  EXPECT_FALSE(r.finish().has_value());
  EXPECT_EQ(n, 2.5);
  EXPECT_EQ(i, 7);
  EXPECT_EQ(str, "x");
  EXPECT_TRUE(b);
  EXPECT_EQ(list, (std::vector<std::string>{"p", "q"}));
  EXPECT_EQ(v, (std::vector<double>{1, 2}));

  const json bad = json::parse(R"({"label": 5})");
  JsonObjectReader r2(bad, "f.json");
  std::string label;
  r2.string("label", label);
  auto e = r2.finish();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->to_string(), "f.json:key label: expected a string, found 5");
}

TEST(JsonObjectReader, RangesRequiredAndUnknownKeys) {
  const json j = json::parse(R"({"t": 30, "huge": 18446744073709551615, "typo_key": 1})");
  {
    JsonObjectReader r(j, "f.json");
    double t = 0;
    r.number("t", t, 0, 10);
    EXPECT_EQ(r.finish()->to_string(), "f.json:key t: expected a number in [0, 10]");
  }
  {
    JsonObjectReader r(j, "f.json");
    int huge = 0;
    double t = 0;
    r.number("t", t, 0, 100);
    r.integer("huge", huge, 0, 100);  // above 2^63: must not wrap into range
    EXPECT_EQ(r.finish()->where, "key huge");
  }
  {
    JsonObjectReader r(j, "f.json");
    double t = 0, huge = 0;
    r.number("t", t, 0, 100);
    r.number("huge", huge, 0, 1e30);
    EXPECT_EQ(r.finish()->to_string(), "f.json:key typo_key: unknown key");
  }
  {
    JsonObjectReader r(j, "f.json", "", UnknownKeys::allowed);
    r.required("name");
    EXPECT_EQ(r.finish()->to_string(), "f.json:key name: missing");
  }
}

TEST(JsonObjectReader, NestedObjectsAndArraysNameTheirPath) {
  const json j = json::parse(R"({"camera": {"fov_deg": "wide"}, "walkers": [{"id": "A"}, {"id": 3}]})");
  {
    JsonObjectReader r(j, "f.json");
    double fov = 0;
    r.object("camera", [&](JsonObjectReader& c) { c.number("fov_deg", fov, 1, 170); });
    r.ignore("walkers");
    EXPECT_EQ(r.finish()->to_string(), "f.json:key camera.fov_deg: expected a number, found the string \"wide\"");
  }
  {
    JsonObjectReader r(j, "f.json");
    std::vector<std::string> ids;
    r.ignore("camera");
    r.objects("walkers", [&](JsonObjectReader& w, const std::string&) {
      std::string id;
      w.nonempty_string("id", id);
      ids.push_back(id);
    });
    EXPECT_EQ(r.finish()->to_string(), "f.json:key walkers[1].id: expected a non-empty string, found 3");
  }
  {
    const json arr = json::parse(R"({"walkers": [1]})");
    JsonObjectReader r(arr, "f.json");
    r.objects("walkers", [&](JsonObjectReader&, const std::string&) {});
    EXPECT_EQ(r.finish()->to_string(), "f.json:key walkers[0]: expected a JSON object, found 1");
  }
}

TEST(JsonObjectReader, UnknownKeyWithControlBytesIsEscaped) {
  const json j = json::parse("{\"bad\\u0001key\": 1}");
  JsonObjectReader r(j, "f.json");
  auto e = r.finish();
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->where.find('\x01'), std::string::npos) << e->where;
  EXPECT_EQ(e->message, "unknown key");
}

}  // namespace
}  // namespace plm
