// unfurl-sim as a program: the fixed --mesh interface, its JSON, and its refusals of bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/test_support.hpp"

namespace {

using unfurl::testing_support::ToolRun;

ToolRun run(const std::string& args) {
  return unfurl::testing_support::run_tool("unfurl-sim", args, false);
}

class UnfurlSim : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("unfurl-sim-test-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    // A flat 0.3 × 0.1 m strip: 4 × 2 vertices, 6 triangles.
    std::ofstream strip(dir_ / "strip.obj");
    strip << "v 0 0 0\nv 0.1 0 0\nv 0.2 0 0\nv 0.3 0 0\n"
             "v 0 0.1 0\nv 0.1 0.1 0\nv 0.2 0.1 0\nv 0.3 0.1 0\n"
             "f 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\n";
    std::ofstream fan(dir_ / "fan.obj");  // three triangles on one edge
    fan << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
    std::ofstream flat(dir_ / "flat.obj");  // a triangle of zero area
    flat << "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

TEST_F(UnfurlSim, PrintsTheFixedJsonFieldsForAnOptimalSolve) {
  const ToolRun r =
      run("--mesh " + path("strip.obj") + " --grasp 4=0,0,1 --grasp 7=0.3,0,1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "optimal");
  for (const char* field : {"objective_m", "max_strain", "iterations", "solve_ms"}) {
    EXPECT_TRUE(j.contains(field)) << field;
  }
  EXPECT_LE(j["max_strain"].get<double>(), 1.03 * (1 + 1e-6));
  // Held by the two top corners 0.3 m apart, every vertex hangs at or below the grippers.
  EXPECT_LT(j["objective_m"].get<double>(), 8.0);
  const ToolRun sdpa = run("--mesh " + path("strip.obj") +
                           " --grasp 4=0,0,1 --grasp 7=0.3,0,1 --backend sdpa --json");
  ASSERT_EQ(sdpa.exit_code, 0);
  EXPECT_NEAR(nlohmann::json::parse(sdpa.out)["objective_m"].get<double>(),
              j["objective_m"].get<double>(), 1e-6 * std::abs(j["objective_m"].get<double>()));
}

TEST_F(UnfurlSim, ReportsAnInfeasibleGraspAsInfeasible) {
  const ToolRun r =
      run("--mesh " + path("strip.obj") + " --grasp 0=0,0,1 --grasp 3=0.5,0,1 --json");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "infeasible");
}

TEST_F(UnfurlSim, RefusesBadInputWithAReason) {
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"--mesh " + path("fan.obj") + " --grasp 0=0,0,1", "not manifold"},
      {"--mesh " + path("flat.obj") + " --grasp 0=0,0,1", "zero area"},
      {"--mesh " + path("strip.obj") + " --grasp 8=0,0,1", "out of range"},
      {"--mesh " + path("strip.obj") + " --grasp 0=0,0,1 --sigma 0.9", "sigma"},
      {"--mesh " + path("strip.obj") + " --grasp 0=0,zero,1", "--grasp"},
      {"--mesh " + path("missing.obj") + " --grasp 0=0,0,1", "missing.obj"},
  };
  for (const auto& c : cases) {
    const ToolRun r = run(c.args + " --json");
    EXPECT_EQ(r.exit_code, 1) << c.args;
    const auto j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << c.args << ": " << r.out;
    EXPECT_EQ(j["status"], "invalid_input") << c.args;
    EXPECT_NE(j["message"].get<std::string>().find(c.expect), std::string::npos)
        << c.args << ": " << j["message"];
  }
  EXPECT_EQ(run("--grasp 0=0,0,1").exit_code, 2);  // neither --mesh nor --garment
}

}  // namespace
