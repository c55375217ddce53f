#pragma once
// The browser client's files, served only from the web folder: a request
// path maps to a file there or to nothing. Refused: any segment that is
// empty, "." or "..", starts with a dot, or holds other characters than
// [A-Za-z0-9._-] (so no traversal however it is encoded, since the path is
// checked after URL decoding), files outside the folder after resolving
// symbolic links, anything but a regular file with a known type.
#include <optional>
#include <string>

namespace plm::serve {

struct StaticFile {
  std::string path;          // the file on disk
  std::string content_type;  // e.g. "text/javascript; charset=utf-8"
};

// `url_path` is the decoded request path ("/" serves index.html).
std::optional<StaticFile> resolve_static(const std::string& web_root, const std::string& url_path);

}  // namespace plm::serve
