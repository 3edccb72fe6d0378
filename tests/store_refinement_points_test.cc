// The design that chose each group of seeds refinement added (schema version 6): recorded with
// the group's runs in one transaction, read back by boundary, stress ratio and first seed.
#include <gtest/gtest.h>

#include <filesystem>

#include "db/store.h"
#include "tests/test_support.h"

namespace flowarrest::db {
namespace {

namespace fs = std::filesystem;

PlannedRun planned(const std::string& hash, double ratio, std::int64_t seed) {
  return {hash, "{}", {0.3, ratio, 1e-4, 1000, seed}};
}

RefinementPoint point(double ratio, std::int64_t first_seed, const std::string& design, int ordinal = 0) {
  return {{0.3, ratio, 1e-4, 1000, first_seed}, 2, ordinal, design, "because " + design};
}

TEST(StoreRefinementPoints, AreRecordedWithTheirRunsAndReadBackInOrder) {
  const fs::path dir = testing::scratch_dir("store_refinement_points");
  Store store = Store::open((dir / "r.sqlite").string());
  const auto id = store.create_or_get_campaign("c", "{}");
  const auto other = store.create_or_get_campaign("other", "{}");
  store.add_runs(id, {planned("grid", 0.4, 1)});
  store.add_refined_runs(id, {planned("b1", 0.35, 4), planned("b2", 0.35, 5)}, {point(0.35, 4, "likelihood")});
  store.add_refined_runs(id, {planned("a1", 0.3, 1), planned("a2", 0.3, 2)}, {point(0.3, 1, "bisection", 1)});
  store.add_refined_runs(id, {}, {point(0.3, 1, "likelihood")});  // recorded before: kept as it was

  const auto points = store.refinement_points(id);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].at.stress_ratio, 0.3);
  EXPECT_EQ(points[0].design, "bisection");
  EXPECT_EQ(points[0].reason, "because bisection");
  EXPECT_EQ(points[0].ordinal, 1);
  EXPECT_EQ(points[1].ordinal, 0);
  EXPECT_EQ(points[1].at.stress_ratio, 0.35);
  EXPECT_EQ(points[1].at.seed, 4);
  EXPECT_EQ(points[1].seeds, 2);
  EXPECT_EQ(points[1].design, "likelihood");
  EXPECT_EQ(points[1].at.n, 1000);
  EXPECT_EQ(store.runs(id).size(), 5u);
  EXPECT_TRUE(store.refinement_points(other).empty()) << "another campaign's points are its own";
  fs::remove_all(dir);
}

TEST(StoreRefinementPoints, AFailedBatchRecordsNeitherItsRunsNorItsPoints) {
  const fs::path dir = testing::scratch_dir("store_refinement_points_failed");
  Store store = Store::open((dir / "r.sqlite").string());
  const auto id = store.create_or_get_campaign("c", "{}");
  RefinementPoint bad = point(0.35, 1, "likelihood");
  bad.seeds = 0;  // refused by the schema
  EXPECT_THROW(store.add_refined_runs(id, {planned("x", 0.35, 1)}, {bad}), StoreError);
  EXPECT_TRUE(store.runs(id).empty());
  EXPECT_TRUE(store.refinement_points(id).empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace flowarrest::db
