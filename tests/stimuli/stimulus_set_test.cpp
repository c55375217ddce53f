// Stimulus-set files: version 2 (packed frames) round trip, version 1 still
// read with the same hash, and every broken frame block refused with its key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "stimuli/base64.h"
#include "stimuli/procedural_walker.h"
#include "stimuli/stimulus_set.h"

namespace {

using nlohmann::json;

const plm::StimulusSet& small_set() {
  static const plm::StimulusSet set = [] {
    plm::StimulusSet s = *plm::builtin_stimulus_set("default21");
    s.walkers.resize(3);
    s.hash = plm::compute_stimulus_set_hash(s);
    return s;
  }();
  return set;
}

// Per process: ctest runs these tests in parallel processes.
std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("plm_stimulus_set_" + std::to_string(getpid()) + "_" + name)).string();
}

json saved_json(int version) {
  const std::string path = temp_path("v" + std::to_string(version) + ".json");
  EXPECT_TRUE(plm::save_stimulus_set(small_set(), path, version).ok());
  std::ifstream in(path);
  json j = json::parse(in);
  std::filesystem::remove(path);
  return j;
}

// Writes j and loads it: the error's text, or "" when it loads.
std::string load_error(const json& j, const std::string& name) {
  const std::string path = temp_path(name);
  std::ofstream(path) << j.dump();
  auto r = plm::load_stimulus_set(path);
  std::filesystem::remove(path);
  return r ? "" : r.error().to_string();
}

}  // namespace

TEST(Base64, KnownAnswersOfRfc4648) {
  const std::pair<const char*, const char*> cases[] = {
      {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"}, {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (auto [plain, coded] : cases) {
    const std::string p = plain;
    EXPECT_EQ(plm::base64_encode(reinterpret_cast<const uint8_t*>(p.data()), p.size()), coded);
    EXPECT_EQ(plm::base64_encode(std::string_view(p)), coded);
    auto back = plm::base64_decode(coded);
    ASSERT_TRUE(back) << coded;
    EXPECT_EQ(std::string(back->begin(), back->end()), p);
  }
}

TEST(Base64, EveryByteValueRoundTrips) {
  std::vector<uint8_t> bytes(256 * 3 + 1);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(i * 7 + 3);
  auto back = plm::base64_decode(plm::base64_encode(bytes.data(), bytes.size()));
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, bytes);
}

TEST(Base64, MalformedTextIsRefused) {
  for (const char* bad : {"Zg=", "Zg", "Z===", "Zm9v!A==", "Zg==Zm8=", "=Zm8", "Zm 9v", "Zm9\n"})
    EXPECT_FALSE(plm::base64_decode(bad)) << bad;
}

TEST(StimulusSetFile, VersionTwoRoundTripKeepsEveryValueAndTheHash) {
  const json j = saved_json(2);
  EXPECT_EQ(j["version"], 2);
  EXPECT_TRUE(j["walkers"][0]["frames"].is_object());
  EXPECT_EQ(j["walkers"][0]["frames"]["encoding"], "base64-f64le");
  const std::string path = temp_path("rt2.json");
  ASSERT_TRUE(plm::save_stimulus_set(small_set(), path).ok());
  auto loaded = plm::load_stimulus_set(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().to_string();
  EXPECT_EQ(loaded->hash, small_set().hash);
  ASSERT_EQ(loaded->walkers.size(), 3u);
  for (size_t w = 0; w < 3; ++w) {
    const plm::Clip &a = small_set().walkers[w].loop, &b = loaded->walkers[w].loop;
    ASSERT_EQ(a.frame_count(), b.frame_count());
    for (int f = 0; f < a.frame_count(); f += 7) {
      // Bit-exact: the block holds the doubles themselves.
      EXPECT_EQ(a.frames[f].root_translation, b.frames[f].root_translation);
      EXPECT_EQ(a.frames[f].local_rotations[5].coeffs(), b.frames[f].local_rotations[5].coeffs());
    }
    EXPECT_EQ(json::parse(loaded->walkers[w].source), json::parse(small_set().walkers[w].source));
  }
}

TEST(StimulusSetFile, VersionOneIsStillReadWithTheSameHash) {
  const json j = saved_json(1);
  EXPECT_EQ(j["version"], 1);
  EXPECT_TRUE(j["walkers"][0]["frames"].is_array());
  EXPECT_EQ(load_error(j, "v1.json"), "");
  // The same content in both versions: the hash in the file is the same.
  EXPECT_EQ(j["hash"], saved_json(2)["hash"]);
}

TEST(StimulusSetFile, VersionTwoIsMuchSmallerToParse) {
  // Not a timing: the packed text is a fraction of the decimal numbers' size.
  EXPECT_LT(saved_json(2).dump().size() * 3, saved_json(1).dump().size() * 2);
}

TEST(StimulusSetFile, BrokenFrameBlocksNameTheirKey) {
  struct Case {
    const char* what;
    std::function<void(json&)> edit;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"encoding", [](json& f) { f["encoding"] = "base64-f32be"; }, "walkers[0].frames.encoding"},
      {"count", [](json& f) { f["count"] = f["count"].get<int>() + 1; }, "walkers[0].frames.data"},
      {"per frame", [](json& f) { f["values_per_frame"] = 10; }, "walkers[0].frames.values_per_frame"},
      {"not base64", [](json& f) { f["data"] = "%%%%"; }, "walkers[0].frames.data"},
      {"truncated", [](json& f) { f["data"] = f["data"].get<std::string>().substr(0, 400); }, "walkers[0].frames.data"},
      {"unknown key", [](json& f) { f["extra"] = 1; }, "walkers[0].frames.extra"},
      {"missing data", [](json& f) { f.erase("data"); }, "walkers[0].frames.data"},
      {"data not a string", [](json& f) { f["data"] = 12; }, "walkers[0].frames.data: expected a string, found 12"},
      {"array in v2", [](json& f) { f = json::array({json::array({0, 0, 0})}); }, "walkers[0].frames"},
  };
  for (const Case& c : cases) {
    json j = saved_json(2);
    c.edit(j["walkers"][0]["frames"]);
    const std::string e = load_error(j, "broken.json");
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": " << e;
  }
}

TEST(StimulusSetFile, NonFiniteOrNonUnitValuesInTheBlockAreRefused) {
  json j = saved_json(2);
  auto bytes = *plm::base64_decode(j["walkers"][1]["frames"]["data"].get<std::string>());
  // Frame 2, value 4 (joint 0's x): a NaN, then a rotation scaled off unit length.
  const size_t per = j["walkers"][1]["frames"]["values_per_frame"].get<size_t>();
  auto with = [&](double v) {
    std::vector<uint8_t> b = bytes;
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    for (int i = 0; i < 8; ++i) b[(2 * per + 4) * 8 + i] = uint8_t(bits >> (8 * i));
    json k = j;
    k["walkers"][1]["frames"]["data"] = plm::base64_encode(b.data(), b.size());
    return load_error(k, "values.json");
  };
  EXPECT_NE(with(std::nan("")).find("walkers[1].frames[2][4]: expected a finite number"), std::string::npos) << with(std::nan(""));
  EXPECT_NE(with(3.0).find("walkers[1].frames[2]: rotation of joint 0 is not a unit quaternion"), std::string::npos) << with(3.0);
}

TEST(StimulusSetFile, UnknownVersionIsRefused) {
  json j = saved_json(2);
  j["version"] = 3;
  EXPECT_NE(load_error(j, "v3.json").find("versions 1 and 2"), std::string::npos);
  EXPECT_FALSE(plm::save_stimulus_set(small_set(), temp_path("never.json"), 3).ok());
}
