// Drives the unfurl-mesh tool (found through UNFURL_BIN, as `make check` sets it, else build/bin).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "unfurl/garment/mesh.hpp"

namespace unfurl::garment {
namespace {

struct ToolRun {
  int status = -1;
  std::string out;
};

std::string tool() {
  const char* bin = std::getenv("UNFURL_BIN");
  return std::string(bin ? bin : "build/bin") + "/unfurl-mesh";
}

ToolRun run(const std::string& args) {
  ToolRun result;
  FILE* pipe = popen((tool() + " " + args + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe))
    result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

class UnfurlMesh : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(tool())) GTEST_SKIP() << "skipped: " << tool() << " not built";
  }
};

TEST_F(UnfurlMesh, PrintsTheMeshAsJsonAndWritesTheObj) {
  const std::string obj = std::filesystem::temp_directory_path() / "unfurl-mesh-test.obj";
  const ToolRun r =
      run("--garment garments/test/infant_pants_6m.yaml --obj " + obj + " --geodesic 0,5 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["id"], "infant_pants_6m");
  const int vertices = json["vertices"], triangles = json["triangles"];
  EXPECT_GT(triangles, 100);
  EXPECT_EQ(json["landmarks"].size(), 5u);
  EXPECT_EQ(json["desired"][0], json["landmarks"]["left_waist"]);
  EXPECT_EQ(json["desired"][1], json["landmarks"]["right_waist"]);
  EXPECT_GT(json["geodesic_m"].get<double>(), 0);
  auto mesh = read_obj(obj);
  ASSERT_TRUE(mesh) << mesh.error().message;
  EXPECT_EQ(mesh->vertex_count(), vertices);
  EXPECT_EQ(mesh->triangle_count(), triangles);
  EXPECT_NEAR(mesh->rest_area_m2(), json["area_m2"].get<double>(), 1e-6);
  // The waist corners in the OBJ are where the outline puts them: at the top, ±0.105 m.
  const int left = json["landmarks"]["left_waist"];
  EXPECT_NEAR(mesh->rest_m(0, left), -0.105, 1e-6);
  std::filesystem::remove(obj);
}

TEST_F(UnfurlMesh, VariantAndAreaChangeTheMesh) {
  const auto base = nlohmann::json::parse(run("--garment garments/test/tshirt_m.yaml --json").out);
  const ToolRun wider =
      run("--garment garments/test/tshirt_m.yaml --variant chest_width_m=+0.10 --json");
  ASSERT_EQ(wider.status, 0) << wider.out;
  const auto w = nlohmann::json::parse(wider.out);
  EXPECT_EQ(w["id"], "tshirt_m+chest_width_m+0.10");
  EXPECT_NEAR(w["measurements_m"]["chest_width_m"].get<double>(), 0.62, 1e-12);
  EXPECT_GT(w["area_m2"].get<double>(), base["area_m2"].get<double>());
  const auto coarse =
      nlohmann::json::parse(run("--garment garments/test/tshirt_m.yaml --area-cm2 60 --json").out);
  EXPECT_LT(coarse["triangles"].get<int>(), base["triangles"].get<int>() / 2);
}

TEST_F(UnfurlMesh, ErrorsExitOneUsageErrorsExitTwo) {
  const ToolRun missing = run("--garment /nonexistent.yaml --json");
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.out, ::testing::HasSubstr("/nonexistent.yaml"));
  const ToolRun bad_variant =
      run("--garment garments/test/tshirt_m.yaml --variant inseam_m=+0.1 --json");
  EXPECT_EQ(bad_variant.status, 1);
  EXPECT_THAT(bad_variant.out, ::testing::HasSubstr("inseam_m"));
  EXPECT_EQ(run("--garment garments/test/tshirt_m.yaml --geodesic 0,99999 --json").status, 1);
  EXPECT_EQ(run("--json").status, 2);
  EXPECT_EQ(run("--garment garments/test/tshirt_m.yaml --variant chest --json").status, 2);
  EXPECT_EQ(run("--garment garments/test/tshirt_m.yaml --geodesic 1 --json").status, 2);
  EXPECT_EQ(run("--garment garments/test/tshirt_m.yaml --area-cm2 wide --json").status, 2);
}

}  // namespace
}  // namespace unfurl::garment
