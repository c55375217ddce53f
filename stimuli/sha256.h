#pragma once
// SHA-256 (FIPS 180-4): the stimulus set's content hash and the inputs of
// every output's provenance.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace plm {

class Sha256 {
 public:
  // automatic: the CPU's SHA instructions where it has them (x86 SHA-NI),
  // else the portable code; portable: always the portable code (tests).
  enum class Implementation { automatic, portable };
  explicit Sha256(Implementation impl = Implementation::automatic);
  // Whether this CPU has the SHA instructions the automatic choice uses.
  static bool hardware_available();
  void update(const void* data, size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  // Lower-case hex digest; the object must not be updated afterwards.
  std::string hex_digest();

 private:
  // Runs the compression function over `blocks` whole 64-byte blocks.
  void compress(const uint8_t* data, size_t blocks);
  bool hardware_ = false;
  uint32_t h_[8];
  uint8_t buffer_[64];
  size_t buffered_ = 0;
  uint64_t total_bytes_ = 0;
};

}  // namespace plm
