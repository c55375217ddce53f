// The database part of the pre-session check (experiment/system_check.h): free
// disk space, a writable folder, the file system's kind; the table; what a
// session stores of the check.
#include "experiment/system_check.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "schema/session_db.h"
#include "temp_dir.h"

using namespace plm::experiment;
namespace fs = std::filesystem;

namespace {

using plm_test::TempDir;

const CheckRow* find(const std::vector<CheckRow>& rows, const std::string& name) {
  for (const auto& r : rows)
    if (r.name == name) return &r;
  return nullptr;
}

}  // namespace

TEST(SystemCheck, WritableFolderPassesAndAnImpossibleFreeSpaceFails) {
  TempDir t;
  CheckConfig c;
  c.min_free_disk_bytes = 0;
  c.allow_volatile_fs = true;  // /tmp may be a tmpfs on a CI machine
  auto rows = check_database_path((t.dir / "P01.sqlite").string(), c);
  ASSERT_EQ(rows.size(), 3u);
  for (const char* name : {"disk_space", "database_writable", "file_system"}) {
    const CheckRow* r = find(rows, name);
    ASSERT_TRUE(r) << name;
    EXPECT_EQ(r->result, CheckResult::pass) << name << ": " << r->measured;
  }
  EXPECT_GT(*find(rows, "disk_space")->value, 0);
  EXPECT_NE(find(rows, "database_writable")->measured.find(t.dir.string()), std::string::npos);
  // The probe file is gone again.
  EXPECT_TRUE(fs::is_empty(t.dir));
  c.min_free_disk_bytes = 1e15;  // a petabyte free: no lab disk has that
  rows = check_database_path((t.dir / "P01.sqlite").string(), c);
  EXPECT_EQ(find(rows, "disk_space")->result, CheckResult::fail);
  EXPECT_EQ(failed_checks(rows), std::vector<std::string>{"disk_space"});
}

TEST(SystemCheck, UnwritableOrMissingFolderFailsTheWritableRow) {
  TempDir t;
  CheckConfig c;
  c.min_free_disk_bytes = 0;
  c.allow_volatile_fs = true;
  // A folder nobody may write to: mode 0555 (root writes there anyway, so
  // as root /proc/self, where even root cannot create a file).
  fs::path locked = t.dir / "locked";
  fs::create_directories(locked);
  if (geteuid() == 0) locked = "/proc/self";
  else fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  auto rows = check_database_path((locked / "P01.sqlite").string(), c);
  const CheckRow* w = find(rows, "database_writable");
  ASSERT_TRUE(w);
  EXPECT_EQ(w->result, CheckResult::fail);
  EXPECT_NE(w->measured.find("cannot create a file in " + locked.string()), std::string::npos) << w->measured;
  EXPECT_NE(format_check_table(rows).find("FAIL"), std::string::npos);
  // A folder that does not exist (SQLite would not create it).
  rows = check_database_path((t.dir / "no" / "such" / "P01.sqlite").string(), c);
  w = find(rows, "database_writable");
  EXPECT_EQ(w->result, CheckResult::fail);
  EXPECT_NE(w->measured.find("does not exist"), std::string::npos);
  EXPECT_EQ(find(rows, "disk_space")->result, CheckResult::pass);  // measured on the nearest existing folder
}

TEST(SystemCheck, NetworkAndVolatileFileSystemsAreRecognised) {
  EXPECT_TRUE(classify_file_system(0x6969).network);                 // NFS
  EXPECT_TRUE(classify_file_system(0xFF534D42).network);             // CIFS
  EXPECT_TRUE(classify_file_system(0xFE534D42).network);             // SMB2
  EXPECT_TRUE(classify_file_system(0x517B).network);                 // SMB
  EXPECT_TRUE(classify_file_system(0x65735546, "fuse.sshfs").network);  // sshfs
  EXPECT_EQ(classify_file_system(0x65735546, "fuse.sshfs").name, "fuse.sshfs");
  EXPECT_FALSE(classify_file_system(0x65735546, "fuseblk").network);    // ntfs-3g: a local disk
  EXPECT_TRUE(classify_file_system(0x01021997).network);             // 9p
  EXPECT_TRUE(classify_file_system(0x01021994).volatile_);           // tmpfs
  const FileSystemKind ext4 = classify_file_system(0xEF53, "ext4");
  EXPECT_FALSE(ext4.network);
  EXPECT_FALSE(ext4.volatile_);
  EXPECT_EQ(ext4.name, "ext4");
  EXPECT_EQ(classify_file_system(0x12345678).name, "type 0x12345678");
}

TEST(SystemCheck, TableNamesEveryRowAndTheExitCodeSaysWhetherOneFailed) {
  TempDir t;
  CheckConfig c;
  c.min_free_disk_bytes = 0;
  c.allow_volatile_fs = true;
  auto display_ok = [] {
    return plm::Result<std::vector<CheckRow>>(std::vector<CheckRow>{
        {"refresh_rate", "59.95 Hz", "60 Hz +- 2 %", CheckResult::pass, 59.95, "Hz"},
        {"input_latency", "not available: not X11", "median <= 10 ms", CheckResult::not_available, {}, ""}});
  };
  std::ostringstream out;
  EXPECT_EQ(run_check((t.dir / "a.sqlite").string(), c, display_ok, out), 0);
  EXPECT_NE(out.str().find("all 5 checks passed"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("check "), std::string::npos);
  EXPECT_NE(out.str().find("n/a"), std::string::npos);
  // No window front end: the display row fails, exit 1, and the summary names it.
  std::ostringstream none;
  EXPECT_EQ(run_check((t.dir / "a.sqlite").string(), c, nullptr, none), 1);
  EXPECT_NE(none.str().find("1 of 4 checks failed: display"), std::string::npos) << none.str();
}

TEST(SystemCheck, ASessionStoresItsCheckAndStimulusSize) {
  TempDir t;
  plm::schema::SessionInfo info;
  info.uuid = plm::schema::new_uuid();
  info.participant = "P01";
  info.design = "random";
  info.config_json = "{}";
  info.mode = "window";
  info.software_version = "test";
  info.stimulus_set_name = "s";
  info.stimulus_set_hash = "h";
  const std::string path = (t.dir / "s.sqlite").string();
  auto db = plm::schema::SessionDb::create(path, info, {});
  ASSERT_TRUE(db.ok()) << db.error().to_string();
  CheckConfig c;
  c.min_free_disk_bytes = 0;
  std::ostringstream err;
  const std::vector<CheckRow> display = {{"vsync", "not locked", "locked", CheckResult::fail, 0.3, "ms"}};
  const auto stored = record_session_check(*db, R"({"units":"degrees","walker_height_deg":8})", display, c, err);
  EXPECT_EQ(stored.size(), 4u);
  EXPECT_NE(err.str().find("pre-session check vsync failed"), std::string::npos) << err.str();
  auto rows = db->checks();
  ASSERT_TRUE(rows.ok()) << rows.error().to_string();
  ASSERT_EQ(rows->size(), 4u);
  EXPECT_EQ((*rows)[0].name, "vsync");
  EXPECT_EQ((*rows)[0].result, "fail");
  EXPECT_EQ(*(*rows)[0].value, 0.3);
  EXPECT_EQ((*rows)[1].name, "disk_space");
  EXPECT_EQ((*rows)[1].unit, "bytes");
  EXPECT_EQ(*db->stimulus_size(), R"({"units":"degrees","walker_height_deg":8})");
  // A merge carries them along.
  auto merged = plm::schema::SessionDb::create_empty((t.dir / "m.sqlite").string());
  ASSERT_TRUE(merged.ok());
  ASSERT_TRUE(db->copy_into(*merged).ok());
  EXPECT_EQ(merged->checks(info.uuid)->size(), 4u);
  EXPECT_EQ(*merged->stimulus_size(info.uuid), *db->stimulus_size());
}
