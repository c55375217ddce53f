#pragma once
// A response body compressed once with gzip, for answers too large to
// compress per request: the stimuli (2.2 MB of JSON for default21). cpp-httplib
// would compress them again for every page load, and with brotli (what browsers
// ask for behind HTTPS) that took 26 s of CPU each.
#include <string>
#include <string_view>

namespace plm::serve {

// gzip (RFC 1952) of `body` at zlib's default level; "" if zlib fails.
std::string gzip_body(std::string_view body);

// Whether an Accept-Encoding header value admits gzip (a "gzip" coding not
// refused with q=0).
bool accepts_gzip(std::string_view accept_encoding);

}  // namespace plm::serve
