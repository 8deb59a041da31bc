#include "unfurl/core/yaml_reader.hpp"

#include <gtest/gtest.h>

namespace unfurl {
namespace {

TEST(YamlReader, ErrorsNameFileLineFieldAndValue) {
  const YAML::Node root = YAML::Load("a:\n  b: [1, 2, x]\n  c: 3\n");
  const YamlReader reader("conf.yaml");
  auto a = reader.child(root, "", "a");
  ASSERT_TRUE(a.ok());
  auto b = reader.vector3((*a)["b"], "a.b");
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().message, "conf.yaml:2: a.b[2]: expected a finite number, got 'x'");
  auto missing = reader.child(*a, "a", "d");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "conf.yaml:2: a.d: missing");
  auto unknown = reader.known_keys(*a, "a", {"b"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message, "conf.yaml:3: a.c: unknown field (known: b)");
  EXPECT_TRUE(reader.known_keys(*a, "a", {"b", "c"}).ok());
  auto c = reader.number((*a)["c"], "a.c");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c, 3.0);
}

}  // namespace
}  // namespace unfurl
