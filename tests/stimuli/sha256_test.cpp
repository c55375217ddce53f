// SHA-256 against the known answers of FIPS 180-4 (NIST's example vectors),
// whole and fed in pieces that straddle the 64-byte blocks.
#include "stimuli/sha256.h"

#include <string>

#include <gtest/gtest.h>

namespace plm {
namespace {

std::string digest(const std::string& text) {
  Sha256 h;
  h.update(text);
  return h.hex_digest();
}

TEST(Sha256, KnownAnswers) {
  EXPECT_EQ(digest(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(digest("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(digest("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(digest(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PiecesGiveTheSameDigestAsTheWhole) {
  std::string text;
  for (int i = 0; i < 1000; ++i) text += char('a' + i % 26);
  for (size_t piece : {1u, 7u, 63u, 64u, 65u, 200u}) {
    Sha256 h;
    for (size_t p = 0; p < text.size(); p += piece) h.update(text.substr(p, piece));
    EXPECT_EQ(h.hex_digest(), digest(text)) << "pieces of " << piece;
  }
}

}  // namespace
}  // namespace plm
