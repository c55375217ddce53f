#include "experiment/system_check.h"
#include "experiment/number_text.h"

#include <fcntl.h>
#include <sys/statfs.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

namespace plm::experiment {
namespace fs = std::filesystem;
namespace {

// Decimal units, as disk makers count: "78.1 GB".
std::string bytes_text(double b) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (std::abs(b) >= 1000 && u < 6) b /= 1000, ++u;
  char s[32];
  std::snprintf(s, sizeof s, u == 0 ? "%.0f %s" : "%.1f %s", b, units[u]);
  return s;
}

// /proc/self/mounts escapes blanks and backslashes in paths as octal (\040).
std::string unescape_mount_path(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 3 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1]))) {
      out += char(std::stoi(s.substr(i + 1, 3), nullptr, 8));
      i += 3;
    } else {
      out += s[i];
    }
  }
  return out;
}

// The type name of the mount holding `path` ("" when /proc/self/mounts is not readable).
std::string mount_type_of(const fs::path& path) {
  std::ifstream in("/proc/self/mounts");
  std::string line, best_type;
  size_t best_len = 0;
  const std::string p = path.string();
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string dev, mnt, type;
    if (!(ls >> dev >> mnt >> type)) continue;
    mnt = unescape_mount_path(mnt);
    const bool inside = p == mnt || mnt == "/" || (p.size() > mnt.size() && p.compare(0, mnt.size(), mnt) == 0 &&
                                                   p[mnt.size()] == '/');
    // Later lines over-mount earlier ones at the same point: >= keeps the last.
    if (inside && mnt.size() >= best_len) best_len = mnt.size(), best_type = type;
  }
  return best_type;
}

// The folder itself when it exists, else its nearest existing ancestor.
fs::path existing_ancestor(fs::path p) {
  std::error_code ec;
  while (!p.empty() && !fs::exists(p, ec) && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  return p.empty() ? fs::path(".") : p;
}

CheckRow row(std::string name, std::string measured, std::string threshold, bool ok) {
  return CheckRow{std::move(name), std::move(measured), std::move(threshold), ok ? CheckResult::pass : CheckResult::fail,
                  std::nullopt, ""};
}

// Creates, writes, fsyncs and removes a small file in `folder`; "" when all of that worked.
std::string probe_write(const fs::path& folder) {
  const fs::path probe = folder / (".plm-check-" + std::to_string(getpid()) + "-" + schema::new_uuid().substr(0, 8));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return std::string("cannot create a file in ") + folder.string() + ": " + std::strerror(errno);
  std::string problem;
  const std::string block(4096, 'p');
  if (::write(fd, block.data(), block.size()) != ssize_t(block.size()))
    problem = std::string("cannot write a file in ") + folder.string() + ": " + std::strerror(errno);
  else if (::fsync(fd) != 0)
    problem = std::string("cannot fsync a file in ") + folder.string() + ": " + std::strerror(errno);
  ::close(fd);
  if (::unlink(probe.c_str()) != 0 && problem.empty())
    problem = "cannot remove the probe file " + probe.string() + ": " + std::strerror(errno);
  return problem;
}

}  // namespace

void read_check_config(JsonObjectReader& r, CheckConfig& c) {
  r.number("duration_s", c.duration_s, 0.1, 600);
  r.number("session_duration_s", c.session_duration_s, 0.1, 600);
  r.number("refresh_tolerance", c.refresh_tolerance, 0, 1);
  r.boolean("require_vsync", c.require_vsync);
  if (const nlohmann::json* v = r.value("max_frame_time_ms")) {
    if (v->is_null()) c.max_frame_time_ms.reset();
    else if (!v->is_number()) r.fail("max_frame_time_ms", "expected a number or null, found " + json_type_name(*v));
    else if (!(v->get<double>() > 0 && v->get<double>() <= 1e6))
      r.fail("max_frame_time_ms", "expected a number in (0, 1e+06] or null");
    else c.max_frame_time_ms = v->get<double>();
  }
  r.integer("max_dropped_frames", c.max_dropped_frames, 0, 100000000);
  r.number("min_free_disk_bytes", c.min_free_disk_bytes, 0, 1e21);
  r.boolean("allow_network_fs", c.allow_network_fs);
  r.boolean("allow_volatile_fs", c.allow_volatile_fs);
  r.number("max_input_latency_ms", c.max_input_latency_ms, 0, 1e6);
  r.integer("latency_samples", c.latency_samples, 1, 10000);
  r.integer("min_width", c.min_width, 0, 100000);
  r.integer("min_height", c.min_height, 0, 100000);
}

nlohmann::json to_json(const CheckConfig& c) {
  return {{"duration_s", c.duration_s},
          {"session_duration_s", c.session_duration_s},
          {"refresh_tolerance", c.refresh_tolerance},
          {"require_vsync", c.require_vsync},
          {"max_frame_time_ms", c.max_frame_time_ms ? nlohmann::json(*c.max_frame_time_ms) : nlohmann::json(nullptr)},
          {"max_dropped_frames", c.max_dropped_frames},
          {"min_free_disk_bytes", c.min_free_disk_bytes},
          {"allow_network_fs", c.allow_network_fs},
          {"allow_volatile_fs", c.allow_volatile_fs},
          {"max_input_latency_ms", c.max_input_latency_ms},
          {"latency_samples", c.latency_samples},
          {"min_width", c.min_width},
          {"min_height", c.min_height}};
}

const char* to_string(CheckResult r) {
  switch (r) {
    case CheckResult::pass: return "pass";
    case CheckResult::fail: return "fail";
    case CheckResult::not_available: return "n/a";
  }
  return "fail";
}

FileSystemKind classify_file_system(unsigned long long magic, const std::string& mount_type) {
  struct Known {
    unsigned long long magic;
    const char* name;
    bool network, volatile_;
  };
  // Magic numbers of linux/magic.h and the file systems' own headers.
  static const Known known[] = {
      {0x6969, "nfs", true, false},          {0x517B, "smb", true, false},
      {0xFF534D42, "cifs", true, false},     {0xFE534D42, "smb2", true, false},
      {0x65735546, "fuse", true, false},     {0x73757245, "coda", true, false},
      {0x5346414F, "afs", true, false},      {0x6B414653, "kafs", true, false},
      {0x00C36400, "ceph", true, false},     {0x01021997, "9p", true, false},
      {0x564C, "ncp", true, false},          {0x7461636F, "ocfs2", true, false},
      {0x01161970, "gfs2", true, false},     {0x0BD00BD0, "lustre", true, false},
      {0x47504653, "gpfs", true, false},     {0x20030528, "orangefs", true, false},
      {0x786F4256, "vboxsf", true, false},   {0x01021994, "tmpfs", false, true},
      {0x858458F6, "ramfs", false, true},    {0xEF53, "ext2/3/4", false, false},
      {0x58465342, "xfs", false, false},     {0x9123683E, "btrfs", false, false},
      {0x2FC12FC1, "zfs", false, false},     {0xF2F52010, "f2fs", false, false},
      {0x4D44, "vfat", false, false},        {0x2011BAB0, "exfat", false, false},
      {0x5346544E, "ntfs", false, false},    {0x794C7630, "overlay", false, false},
      {0x482B, "hfsplus", false, false},     {0x3153464A, "jfs", false, false},
      {0x52654973, "reiserfs", false, false}, {0xCA451A4E, "bcachefs", false, false},
      {0x3434, "nilfs", false, false},       {0x9660, "iso9660", false, false},
      {0x73717368, "squashfs", false, false}, {0x9FA0, "proc", false, false},
      {0x62656572, "sysfs", false, false},
  };
  FileSystemKind k;
  char hex[32];
  std::snprintf(hex, sizeof hex, "type 0x%llx", magic);
  k.name = hex;
  for (const auto& e : known)
    if (e.magic == magic) k.name = e.name, k.network = e.network, k.volatile_ = e.volatile_;
  if (!mount_type.empty()) {
    // fuseblk: a FUSE driver of a local block device (ntfs-3g, exfat-fuse).
    if (mount_type == "fuseblk") k.network = false;
    static const char* network_types[] = {"nfs", "nfs4", "cifs", "smb3", "smbfs", "9p", "afs", "ceph", "glusterfs",
                                          "lustre", "gpfs", "davfs", "sshfs", "fuse.sshfs", "vboxsf"};
    for (const char* t : network_types) k.network = k.network || mount_type == t;
    k.name = mount_type;
  }
  return k;
}

std::vector<CheckRow> check_database_path(const std::string& db_path, const CheckConfig& c) {
  std::error_code ec;
  const fs::path db = db_path.empty() ? fs::path() : fs::absolute(db_path, ec);
  const fs::path folder = db_path.empty() ? fs::current_path(ec) : db.parent_path();
  const std::string where = folder.string() + (db_path.empty() ? " (no --db: the current folder)" : "");
  const fs::path existing = existing_ancestor(folder);
  std::vector<CheckRow> rows;

  // disk_space
  struct statvfs v {};
  if (::statvfs(existing.c_str(), &v) == 0) {
    const double free_bytes = double(v.f_bavail) * double(v.f_frsize);
    CheckRow r = row("disk_space", bytes_text(free_bytes) + " free in " + existing.string(),
                     ">= " + bytes_text(c.min_free_disk_bytes) + " (check.min_free_disk_bytes " +
                         short_number(c.min_free_disk_bytes) + ")",
                     free_bytes >= c.min_free_disk_bytes);
    r.value = free_bytes, r.unit = "bytes";
    rows.push_back(r);
  } else {
    rows.push_back(row("disk_space", std::string("cannot measure: ") + std::strerror(errno),
                       ">= " + bytes_text(c.min_free_disk_bytes), false));
  }

  // database_writable
  const bool folder_exists = fs::is_directory(folder, ec);
  std::string problem;
  if (!folder_exists)
    problem = fs::exists(folder, ec) ? folder.string() + " is not a folder"
                                     : folder.string() + " does not exist (SQLite does not create folders)";
  else
    problem = probe_write(folder);
  std::string note;
  if (problem.empty() && !db_path.empty() && fs::exists(db, ec)) {
    if (::access(db.c_str(), W_OK) != 0)
      problem = db.string() + " exists and is not writable: " + std::strerror(errno);
    else
      note = "; " + db.filename().string() + " exists (continue it with --resume, or --force moves it aside)";
  }
  rows.push_back(row("database_writable",
                     problem.empty() ? "created, wrote, fsync'ed and removed a file in " + where + note : problem,
                     "a file can be created and synced there", problem.empty()));

  // file_system
  struct statfs sf {};
  if (::statfs(existing.c_str(), &sf) == 0) {
    std::error_code ec2;
    const fs::path canonical = fs::weakly_canonical(existing, ec2);
    const FileSystemKind k = classify_file_system((unsigned long long)(unsigned long)sf.f_type,
                                                  mount_type_of(ec2 ? existing : canonical));
    char magic[24];
    std::snprintf(magic, sizeof magic, "0x%lx", (unsigned long)sf.f_type);
    std::string what = k.name + " (" + magic + ")";
    bool ok = true;
    if (k.network) {
      what += ": a network or user-space file system";
      ok = c.allow_network_fs;
    } else if (k.volatile_) {
      what += ": in memory, lost at power off";
      ok = c.allow_volatile_fs;
    } else {
      what += ", local";
    }
    std::string threshold = c.allow_network_fs ? "network allowed (check.allow_network_fs)"
                                               : "local: not NFS, SMB, FUSE (sshfs), 9p, ...";
    threshold += c.allow_volatile_fs ? "; tmpfs allowed (check.allow_volatile_fs)" : "; not tmpfs";
    rows.push_back(row("file_system", what, threshold, ok));
  } else {
    rows.push_back(row("file_system", std::string("cannot measure: ") + std::strerror(errno), "local disk", false));
  }
  return rows;
}

std::string format_check_table(const std::vector<CheckRow>& rows) {
  size_t w0 = 5, w1 = 8, w2 = 9;
  for (const auto& r : rows) {
    w0 = std::max(w0, r.name.size());
    w1 = std::max(w1, r.measured.size());
    w2 = std::max(w2, r.threshold.size());
  }
  std::ostringstream s;
  auto line = [&](const std::string& a, const std::string& b, const std::string& c, const std::string& d) {
    s << a << std::string(w0 - a.size() + 2, ' ') << b << std::string(w1 - b.size() + 2, ' ') << c
      << std::string(w2 - c.size() + 2, ' ') << d << "\n";
  };
  line("check", "measured", "threshold", "result");
  for (const auto& r : rows)
    line(r.name, r.measured, r.threshold, r.result == CheckResult::fail ? "FAIL" : to_string(r.result));
  return s.str();
}

std::vector<std::string> failed_checks(const std::vector<CheckRow>& rows) {
  std::vector<std::string> out;
  for (const auto& r : rows)
    if (r.result == CheckResult::fail) out.push_back(r.name);
  return out;
}

std::vector<schema::CheckRecord> to_records(const std::vector<CheckRow>& rows, const std::string& at) {
  std::vector<schema::CheckRecord> out;
  for (const auto& r : rows) out.push_back({at, r.name, r.measured, r.value, r.unit, r.threshold, to_string(r.result)});
  return out;
}

std::vector<CheckRow> record_session_check(schema::SessionDb& db, const std::string& stimulus_size_json,
                                           const std::vector<CheckRow>& display_rows, const CheckConfig& c,
                                           std::ostream& err) {
  std::vector<CheckRow> rows = display_rows;
  for (auto& r : check_database_path(db.path(), c)) rows.push_back(std::move(r));
  if (!stimulus_size_json.empty()) db.set_stimulus_size(stimulus_size_json);
  if (auto s = db.append_checks(to_records(rows, schema::utc_now_iso8601())); !s)
    err << "plm-experiment: warning: the pre-session check could not be recorded: " << s.error().to_string() << "\n";
  for (const auto& r : rows)
    if (r.result == CheckResult::fail)
      err << "warning: pre-session check " << r.name << " failed: " << r.measured << " (threshold: " << r.threshold
          << ")\n";
  return rows;
}

int run_check(const std::string& db_path, const CheckConfig& c,
              const std::function<Result<std::vector<CheckRow>>()>& display, std::ostream& out) {
  std::vector<CheckRow> rows;
  if (!display) {
    rows.push_back(row("display", "this build has no window front end (built without PLM_BUILD_GUI)",
                       "an OpenGL 3.3 core window", false));
  } else if (auto d = display(); !d) {
    rows.push_back(row("display", d.error().to_string(), "an OpenGL 3.3 core window", false));
  } else {
    rows = *d;
  }
  for (auto& r : check_database_path(db_path, c)) rows.push_back(std::move(r));
  out << format_check_table(rows);
  const auto failed = failed_checks(rows);
  if (failed.empty()) {
    out << "plm-experiment --check: all " << rows.size() << " checks passed\n";
  } else {
    out << "plm-experiment --check: " << failed.size() << " of " << rows.size() << " checks failed:";
    for (size_t i = 0; i < failed.size(); ++i) out << (i ? ", " : " ") << failed[i];
    out << "\n";
  }
  out.flush();
  return failed.empty() ? 0 : 1;
}

}  // namespace plm::experiment
