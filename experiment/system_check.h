#pragma once
// The pre-session check (plm-experiment --check, docs/plm-experiment.md
// "Checking the lab set-up"): its thresholds (the study configuration's
// "check" object), its rows, the checks of where the session database will go
// (free disk space, writable, not on a network or volatile file system) and
// the table. The display rows are measured by experiment/gl/display_check.h.
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "schema/session_db.h"
#include "stimuli/json_reader.h"
#include "stimuli/result.h"

namespace plm::experiment {

// The study configuration's "check" object: how long to measure and every threshold.
struct CheckConfig {
  double duration_s = 2.0;          // --check: the refresh rate is measured this long, then the grid drawn this long
  double session_duration_s = 0.5;  // the same measurements at the start of every session
  double refresh_tolerance = 0.02;  // |measured / nominal − 1| at most
  bool require_vsync = true;        // buffer swaps must wait for the display's refresh
  std::optional<double> max_frame_time_ms;  // p99 of the grid's render time; null: one refresh period
  int max_dropped_frames = 0;       // while the grid is drawn
  double min_free_disk_bytes = 1e8; // where the database goes
  bool allow_network_fs = false;    // NFS, CIFS/SMB, FUSE (sshfs, ...), 9p, AFS, Ceph, ...
  bool allow_volatile_fs = false;   // tmpfs, ramfs: lost at power off
  double max_input_latency_ms = 10; // median of the input self-test
  int latency_samples = 20;         // synthetic events of the input self-test
  int min_width = 1024, min_height = 768;  // the monitor's resolution, pixels
};

void read_check_config(JsonObjectReader& r, CheckConfig& c);
nlohmann::json to_json(const CheckConfig& c);

enum class CheckResult { pass, fail, not_available };
const char* to_string(CheckResult r);  // "pass", "fail", "n/a"

// One row of the table: check name, what was measured, the threshold, result.
struct CheckRow {
  std::string name;
  std::string measured;
  std::string threshold;
  CheckResult result = CheckResult::pass;
  std::optional<double> value;  // the measured number, in `unit`
  std::string unit;
};

// How a file system type (statfs f_type, and the type name /proc/self/mounts
// gives, e.g. "fuse.sshfs") is classified.
struct FileSystemKind {
  std::string name;        // "ext4", "nfs", "fuse.sshfs", "type 0x1234abcd"
  bool network = false;    // NFS, CIFS/SMB, FUSE (sshfs and other user-space file systems), 9p, AFS, Ceph, ...
  bool volatile_ = false;  // tmpfs, ramfs
};
FileSystemKind classify_file_system(unsigned long long magic, const std::string& mount_type = "");

// The folder the database goes in ("" = the current folder): disk_space,
// database_writable (creates, writes, fsyncs and removes a probe file there;
// an existing database must be writable too) and file_system rows.
std::vector<CheckRow> check_database_path(const std::string& db_path, const CheckConfig& c);

// The table as --check prints it: columns check, measured, threshold, result.
std::string format_check_table(const std::vector<CheckRow>& rows);
// Names of the failed rows ("n/a" rows do not fail).
std::vector<std::string> failed_checks(const std::vector<CheckRow>& rows);

// The rows as stored at a session's start (all with the same time `at`).
std::vector<schema::CheckRecord> to_records(const std::vector<CheckRow>& rows, const std::string& at);

// At a session's start: records the stimulus size and the display rows
// measured by the window (`display_rows`) together with the database rows of
// db.path() in `db`, and names each failed check on `err` as a warning (the
// session goes on). Returns the rows stored.
std::vector<CheckRow> record_session_check(schema::SessionDb& db, const std::string& stimulus_size_json,
                                           const std::vector<CheckRow>& display_rows, const CheckConfig& c,
                                           std::ostream& err);

// plm-experiment --check: the database rows for `db_path`, then the display
// rows from `display` (null: this build has no window front end; an error: no
// window could be opened), the table on `out` and a summary line. Returns 0
// when no row failed, 1 otherwise.
int run_check(const std::string& db_path, const CheckConfig& c,
              const std::function<Result<std::vector<CheckRow>>()>& display, std::ostream& out);

}  // namespace plm::experiment
