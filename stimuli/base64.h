#pragma once
// Base64 (RFC 4648, standard alphabet, '=' padding), for the binary frame
// block of stimulus-set files (version 2): a JSON string that parses in one
// pass instead of a few hundred thousand decimal numbers; and for the images
// the HTML reports embed as data: URLs.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace plm {

std::string base64_encode(const uint8_t* bytes, size_t n);
// The same for bytes held in a string (PNG data for data: URLs in reports).
std::string base64_encode(std::string_view bytes);

// Strict: the length is a multiple of 4, only alphabet characters, padding
// only at the end. nullopt otherwise (the caller names file and key).
std::optional<std::vector<uint8_t>> base64_decode(std::string_view text);

}  // namespace plm
