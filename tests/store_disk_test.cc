// The store on a full or read-only disk: a clear one-line error, nothing corrupted. These
// mount a small tmpfs, so they need root (CI runs as root); elsewhere they are skipped with a
// message.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "db/store.h"
#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;
using db::Store;

class SmallDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir(std::string("store_disk_") +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
    if (mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=1m") != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs here (needs root): the full- and read-only-disk paths are not tested";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) umount2(dir_.c_str(), MNT_DETACH);
    fs::remove_all(dir_);
  }
  std::string db() const { return (dir_ / "r.sqlite").string(); }

  static db::ResultRecord big_result() {
    db::ResultRecord r;
    r.outcome = "arrest";
    r.measured.assign(db::kMeasuredNames.size(), {0.5, 0.01});
    r.summary_json = std::string(200000, 'x');  // larger than what is left on the disk
    return r;
  }

  fs::path dir_;
  bool mounted_ = false;
};

TEST_F(SmallDisk, FullDiskIsAClearErrorAndCorruptsNothing) {
  std::int64_t run = 0;
  {
    Store store = Store::open(db());
    const auto c = store.create_or_get_campaign("c", "{}");
    run = store.add_run(c, "h1", "{}", {0.3, 0.1, 1e-4, 100, 1}).first;
    store.mark_running(run, "host", 1);
  }
  {
    // Fill what is left of the disk.
    std::ofstream filler(dir_ / "filler", std::ios::binary);
    const std::string block(4096, '\0');
    while (filler.write(block.data(), block.size())) {
    }
  }
  try {
    // Opening may already fail (WAL needs room for its -shm file), or the write does.
    Store store = Store::open(db());
    store.mark_done(run, big_result(), {});
    ADD_FAILURE() << "writing on a full disk succeeded";
  } catch (const db::StoreError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("r.sqlite"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  fs::remove(dir_ / "filler");
  Store store = Store::open(db());
  EXPECT_TRUE(store.integrity_ok());
  EXPECT_EQ(store.run_by_hash("h1")->status, db::RunStatus::kRunning) << "the failed write left no trace";
  store.mark_done(run, big_result(), {});  // with room again it goes through
  EXPECT_EQ(store.run_by_hash("h1")->status, db::RunStatus::kDone);
}

TEST_F(SmallDisk, ReadOnlyDiskRefusesWritingButServesQueries) {
  {
    Store store = Store::open(db());
    store.create_or_get_campaign("c", "{}");
  }
  ASSERT_EQ(mount(nullptr, dir_.c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr), 0);
  try {
    Store::open(db());
    ADD_FAILURE() << "opened read-write on a read-only disk";
  } catch (const db::StoreError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("r.sqlite"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  const Store reader = Store::open(db(), Store::Mode::kReadOnly);
  EXPECT_EQ(reader.campaign_names(), std::vector<std::string>{"c"});
}

}  // namespace
}  // namespace flowarrest
