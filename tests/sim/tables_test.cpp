#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "test_meshes.hpp"
#include "unfurl/core/atomic_file.hpp"
#include "unfurl/sim/table_file.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::sim {
namespace {

constexpr double kSigma = 1.03;

std::string temp_dir() {
  char pattern[] = "/tmp/unfurl-tables-XXXXXX";
  return mkdtemp(pattern);
}

double rest_distance(const ClothModel& model, int i, int j) {
  return (model.rest_m().col(i) - model.rest_m().col(j)).norm();
}

TEST(HangingTable, DepthsAreConsistentAndBoundedByTheStrainLimit) {
  // A flat, convex strip: geodesic = Euclidean, so no vertex can hang deeper than σ·|X_i − X_j|.
  auto model = ClothModel::create(testing::flat_grid(0.4, 0.2, 4, 2), kSigma).value();
  ThreadPool pool(2);
  const HangingTable table = compute_hanging_table(pool, model, ipm_solver_factory());
  const int n = model.vertex_count();
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(table.status[i], uint8_t(SolveStatus::optimal)) << "held " << i;
    EXPECT_NEAR(table.depth(i, i), 0.0, 1e-6);
    float deepest = 0;
    for (int j = 0; j < n; ++j) {
      EXPECT_GE(table.depth(i, j), -1e-6);
      EXPECT_LE(table.depth(i, j), kSigma * rest_distance(model, i, j) + 1e-5)
          << "held " << i << " other " << j;
      deepest = std::max(deepest, table.depth(i, j));
    }
    EXPECT_FLOAT_EQ(table.height_m[i], deepest);
  }
  // Held by a corner, the opposite corner hangs lowest, nearly at σ times the diagonal.
  const int corner = 0, opposite = n - 1;
  int lowest = 0;
  for (int j = 0; j < n; ++j) {
    if (table.depth(corner, j) > table.depth(corner, lowest)) lowest = j;
  }
  EXPECT_EQ(lowest, opposite);
  EXPECT_GT(table.depth(corner, opposite), 0.95 * kSigma * rest_distance(model, corner, opposite));
}

// A small two-sided sheet with its hanging table, for the pair-table tests. The geodesic is
// replaced by a generous bound (rest distance + 0.2 m): these tests are about sharding and
// files, not about where the separation is clipped.
class SmallSheet : public ::testing::Test {
 protected:
  ClothModel model = ClothModel::create(testing::two_sided_grid(0.2, 0.2, 2, 2), kSigma).value();
  ThreadPool pool{2};
  SolverFactory factory = ipm_solver_factory();
  HangingTable hanging = compute_hanging_table(pool, model, factory);
  std::function<double(int, int)> geodesic = [this](int i, int j) {
    return rest_distance(model, i, j) + 0.2;
  };
};

TEST_F(SmallSheet, ShardsAreDisjointAndTheirUnionIsTheWholeTable) {
  const PairTable whole = compute_pair_table(pool, model, factory, hanging, geodesic, {0, 1});
  ASSERT_EQ(whole.records.size(), pair_count(model.vertex_count()));
  std::set<std::pair<int, int>> seen;
  size_t total = 0;
  for (int k = 0; k < 3; ++k) {
    const PairTable shard = compute_pair_table(pool, model, factory, hanging, geodesic, {k, 3});
    for (const auto& rec : shard.records) {
      EXPECT_TRUE(seen.insert({rec.first, rec.second}).second) << "pair in two shards";
      // The same pair gives the same result whichever shard computed it.
      const auto& ref = *std::find_if(whole.records.begin(), whole.records.end(), [&](auto& r) {
        return r.first == rec.first && r.second == rec.second;
      });
      EXPECT_EQ(rec.status, ref.status);
      EXPECT_EQ(rec.separation_m, ref.separation_m);
      EXPECT_EQ(rec.positions_m, ref.positions_m);
    }
    total += shard.records.size();
  }
  EXPECT_EQ(total, whole.records.size());
  for (const auto& rec : whole.records) {
    EXPECT_LT(rec.first, rec.second);
    EXPECT_GT(rec.separation_m, 0.f);
    if (rec.status == SolveStatus::optimal) {
      EXPECT_EQ(rec.positions_m.size(), size_t(3 * model.vertex_count()));
      // Grippers at ±sep/2 on y, at height 0.
      EXPECT_NEAR(rec.positions_m[3 * rec.first + 1], rec.separation_m / 2, 1e-6);
      EXPECT_NEAR(rec.positions_m[3 * rec.second + 1], -rec.separation_m / 2, 1e-6);
    }
  }
}

TEST_F(SmallSheet, TableFilesRoundTripAndRejectCorruptionAndOtherMeshes) {
  const PairTable pairs = compute_pair_table(pool, model, factory, hanging, geodesic, {1, 2});
  const std::string dir = temp_dir();
  const std::string hanging_path = dir + "/a.hanging.tbl", pairs_path = dir + "/a.pairs.tbl";
  ASSERT_TRUE(write_hanging_table(hanging_path, model, hanging));
  ASSERT_TRUE(write_pair_table(pairs_path, model, pairs));

  auto hanging_back = read_hanging_table(hanging_path, model);
  ASSERT_TRUE(hanging_back) << hanging_back.error().message;
  EXPECT_EQ(hanging_back->depth_m, hanging.depth_m);
  EXPECT_EQ(hanging_back->height_m, hanging.height_m);
  auto pairs_back = read_pair_table(pairs_path, model);
  ASSERT_TRUE(pairs_back) << pairs_back.error().message;
  EXPECT_EQ(pairs_back->shard_index, 1);
  EXPECT_EQ(pairs_back->shard_count, 2);
  ASSERT_EQ(pairs_back->records.size(), pairs.records.size());
  EXPECT_EQ(pairs_back->records.back().positions_m, pairs.records.back().positions_m);

  // One flipped byte in the payload.
  std::string bytes = read_file(pairs_path).value();
  bytes[bytes.size() / 2] ^= 0x40;
  ASSERT_TRUE(write_file_atomic(dir + "/corrupt.tbl", bytes));
  auto corrupt = read_pair_table(dir + "/corrupt.tbl", model);
  ASSERT_FALSE(corrupt);
  EXPECT_NE(corrupt.error().message.find("checksum"), std::string::npos);
  EXPECT_NE(corrupt.error().message.find("corrupt.tbl"), std::string::npos);
  // Truncated.
  ASSERT_TRUE(write_file_atomic(dir + "/short.tbl", bytes.substr(0, 12)));
  EXPECT_FALSE(read_pair_table(dir + "/short.tbl", model));
  // A kind mismatch and another mesh.
  auto wrong_kind = read_pair_table(hanging_path, model);
  ASSERT_FALSE(wrong_kind);
  EXPECT_NE(wrong_kind.error().message.find("kind"), std::string::npos);
  auto other = ClothModel::create(testing::two_sided_grid(0.2, 0.3, 2, 2), kSigma).value();
  auto stale = read_hanging_table(hanging_path, other);
  ASSERT_FALSE(stale);
  EXPECT_NE(stale.error().message.find("another mesh"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Shard, ParsesKOfNAndRejectsTheRest) {
  auto shard = parse_shard("2/5");
  ASSERT_TRUE(shard);
  EXPECT_EQ(shard->index, 2);
  EXPECT_EQ(shard->count, 5);
  for (const char* bad : {"5/5", "-1/3", "1/0", "a/b", "1", "1/2/3", ""}) {
    EXPECT_FALSE(parse_shard(bad)) << bad;
  }
}

}  // namespace
}  // namespace unfurl::sim
