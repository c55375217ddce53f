#include "stimuli/base64.h"

#include <array>

namespace plm {

namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// 0..63 for alphabet characters, -1 for everything else (padding included).
constexpr std::array<int8_t, 256> decode_table() {
  std::array<int8_t, 256> t{};
  for (auto& v : t) v = -1;
  for (int i = 0; i < 64; ++i) t[static_cast<uint8_t>(kAlphabet[i])] = static_cast<int8_t>(i);
  return t;
}
constexpr auto kDecode = decode_table();

}  // namespace

std::string base64_encode(const uint8_t* bytes, size_t n) {
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    // Three bytes become four 6-bit digits; a short tail is padded with '='.
    const uint32_t b0 = bytes[i];
    const uint32_t b1 = i + 1 < n ? bytes[i + 1] : 0;
    const uint32_t b2 = i + 2 < n ? bytes[i + 2] : 0;
    const uint32_t v = b0 << 16 | b1 << 8 | b2;
    out.push_back(kAlphabet[v >> 18 & 63]);
    out.push_back(kAlphabet[v >> 12 & 63]);
    out.push_back(i + 1 < n ? kAlphabet[v >> 6 & 63] : '=');
    out.push_back(i + 2 < n ? kAlphabet[v & 63] : '=');
  }
  return out;
}

std::string base64_encode(std::string_view bytes) {
  return base64_encode(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

std::optional<std::vector<uint8_t>> base64_decode(std::string_view text) {
  if (text.size() % 4 != 0) return std::nullopt;
  size_t pad = 0;
  if (!text.empty() && text.back() == '=') pad = text.size() >= 2 && text[text.size() - 2] == '=' ? 2 : 1;
  const size_t quads = text.size() / 4;
  std::vector<uint8_t> out(quads * 3 - pad);
  // Every quad but the last has four digits: decode them without branches
  // on the digit count (stimulus sets hold megabytes of these), checking
  // all four table entries at once (-1 sets the sign bit).
  const size_t full = quads == 0 ? 0 : quads - 1;
  const auto* in = reinterpret_cast<const uint8_t*>(text.data());
  uint8_t* o = out.data();
  for (size_t q = 0; q < full; ++q, in += 4, o += 3) {
    const int32_t a = kDecode[in[0]], b = kDecode[in[1]], c = kDecode[in[2]], d = kDecode[in[3]];
    if ((a | b | c | d) < 0) return std::nullopt;
    const uint32_t v = static_cast<uint32_t>(a) << 18 | static_cast<uint32_t>(b) << 12 | static_cast<uint32_t>(c) << 6 |
                       static_cast<uint32_t>(d);
    o[0] = static_cast<uint8_t>(v >> 16), o[1] = static_cast<uint8_t>(v >> 8), o[2] = static_cast<uint8_t>(v);
  }
  if (quads == 0) return out;
  // The last quad: 2, 3 or 4 digits before the padding.
  const size_t digits = 4 - pad;
  uint32_t v = 0;
  for (size_t k = 0; k < 4; ++k) {
    int d = 0;
    if (k < digits) {
      d = kDecode[in[k]];
      if (d < 0) return std::nullopt;
    }
    v = v << 6 | static_cast<uint32_t>(d);
  }
  o[0] = static_cast<uint8_t>(v >> 16);
  if (digits > 2) o[1] = static_cast<uint8_t>(v >> 8);
  if (digits > 3) o[2] = static_cast<uint8_t>(v);
  return out;
}

}  // namespace plm
