// SHA-256 against the known answers of FIPS 180-4 (NIST's example vectors),
// whole and fed in pieces that straddle the 64-byte blocks.
#include "stimuli/sha256.h"

#include <cstdio>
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

// The CPU's SHA instructions (where it has them) and the portable code give
// the same digests for every length around the block and padding edges.
TEST(Sha256, HardwareAndPortableCodeAgree) {
  std::string text;
  uint32_t x = 12345;
  for (int i = 0; i < 5000; ++i) text += char((x = x * 1103515245u + 12345u) >> 24);
  for (size_t n : {0u, 1u, 55u, 56u, 63u, 64u, 65u, 119u, 120u, 127u, 128u, 129u, 1000u, 4096u, 5000u}) {
    Sha256 fast, portable(Sha256::Implementation::portable);
    fast.update(text.data(), n);
    portable.update(text.data(), n);
    EXPECT_EQ(fast.hex_digest(), portable.hex_digest()) << n << " bytes";
  }
  Sha256 portable(Sha256::Implementation::portable);
  portable.update("abc");
  EXPECT_EQ(portable.hex_digest(), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::printf("SHA instructions %s on this CPU\n", Sha256::hardware_available() ? "used" : "not available");
}

}  // namespace
}  // namespace plm
