#include "serve/static_files.h"

#include <filesystem>
#include <map>

namespace plm::serve {
namespace fs = std::filesystem;
namespace {

bool safe_segment(const std::string& s) {
  if (s.empty() || s[0] == '.' || s.size() > 128) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
  return true;
}

std::optional<std::string> type_of(const fs::path& p) {
  static const std::map<std::string, std::string> types{
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},   {".svg", "image/svg+xml"},
      {".png", "image/png"},                 {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"}};
  auto it = types.find(p.extension().string());
  if (it == types.end()) return std::nullopt;
  return it->second;
}

}  // namespace

std::optional<StaticFile> resolve_static(const std::string& web_root, const std::string& url_path) {
  if (url_path.empty() || url_path[0] != '/') return std::nullopt;
  const std::string rel = url_path == "/" ? "index.html" : url_path.substr(1);
  fs::path p;
  size_t start = 0;
  while (start <= rel.size()) {
    const size_t end = rel.find('/', start);
    const std::string seg = rel.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!safe_segment(seg)) return std::nullopt;
    p /= seg;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  std::error_code ec;
  const fs::path root = fs::canonical(web_root, ec);
  if (ec) return std::nullopt;
  const fs::path file = fs::canonical(root / p, ec);
  if (ec || !fs::is_regular_file(file, ec)) return std::nullopt;
  // Inside the folder even after symbolic links are followed.
  auto [r, f] = std::mismatch(root.begin(), root.end(), file.begin(), file.end());
  if (r != root.end()) return std::nullopt;
  auto type = type_of(file);
  if (!type) return std::nullopt;
  return StaticFile{file.string(), *type};
}

}  // namespace plm::serve
