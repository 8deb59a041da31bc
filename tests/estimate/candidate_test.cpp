#include "unfurl/estimate/candidate.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace unfurl::estimate {
namespace {

sim::HangingTable two_vertex_table() {
  sim::HangingTable table;
  table.vertex_count = 2;
  table.depth_m = {0, 0.4f, 0.4f, 0};
  table.height_m = {0.4f, 0.4f};
  table.status.assign(2, uint8_t(sim::SolveStatus::optimal));
  return table;
}

TEST(Candidate, AcceptsACompleteTable) {
  auto candidate = make_candidate("towel", two_vertex_table());
  ASSERT_TRUE(candidate) << candidate.error().message;
  EXPECT_EQ(candidate->id, "towel");
  EXPECT_EQ(candidate->vertex_count(), 2);
}

TEST(Candidate, RejectsFailedRowsWrongSizesAndNonFiniteDepthsNamingWhere) {
  auto failed = two_vertex_table();
  failed.status[1] = uint8_t(sim::SolveStatus::iteration_limit);
  auto result = make_candidate("towel", failed);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("candidate towel: hanging table: status: held vertex 1"),
            std::string::npos)
      << result.error().message;

  auto short_depths = two_vertex_table();
  short_depths.depth_m.pop_back();
  result = make_candidate("towel", short_depths);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("depth_m"), std::string::npos);

  auto nan_depth = two_vertex_table();
  nan_depth.depth_m[1] = std::nanf("");
  result = make_candidate("towel", nan_depth);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("held vertex 0, vertex 1"), std::string::npos)
      << result.error().message;

  EXPECT_FALSE(make_candidate("empty", sim::HangingTable{}));
}

}  // namespace
}  // namespace unfurl::estimate
