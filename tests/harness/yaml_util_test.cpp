// SPDX-License-Identifier: GPL-3.0-or-later
// The YAML reading layer of both config kinds (yaml_util.hpp): duplicate keys, which yaml-cpp
// accepts silently, are rejected at any depth with the file, the line of the second key and the
// key's path; nested aliases are walked once; typed reads name the key.

#include <gtest/gtest.h>

#include <string>

#include "support/files.hpp"
#include "vox/core/error.hpp"
#include "yaml_util.hpp"

namespace vox::harness {
namespace {

using test::error_of;

std::string load_error(const std::string& text) {
  return error_of<InvalidInput>([&] { yaml::load(text, "d.yaml"); });
}

TEST(YamlUtil, DuplicateKeysAreRejectedAtAnyDepthWithFileLineAndKey) {
  EXPECT_EQ(load_error("a: 1\nb: 2\na: 3\n"), "d.yaml:3: a: duplicate key (first at line 1)");
  EXPECT_EQ(load_error("grid:\n  resolution: 32\n  resolution: 64\n"),
            "d.yaml:3: grid.resolution: duplicate key (first at line 2)");
  EXPECT_EQ(
      load_error("cameras:\n  - {ortho: [0, 0, -1]}\n  - {persp: [0, 0, 3], fov: 30, fov: 40}\n"),
      "d.yaml:3: cameras[1].fov: duplicate key (first at line 3)");
  EXPECT_EQ(load_error("x:\n  - - {k: 1}\n    - {k: 1, k: 2}\n"),
            "d.yaml:3: x[0][1].k: duplicate key (first at line 3)");
  // Quoting does not make two keys different.
  EXPECT_EQ(load_error("name: a\n\"name\": b\n"),
            "d.yaml:2: name: duplicate key (first at line 1)");
}

TEST(YamlUtil, EqualKeysInDifferentMappingsAndAliasesAreFine) {
  const YAML::Node n = yaml::load(
      "a: {k: 1}\nb: {k: 2}\nlist: [{k: 1}, {k: 2}]\nbase: &b {x: 1, y: 2}\nuse: *b\n", "d.yaml");
  EXPECT_EQ(n["b"]["k"].as<int>(), 2);
  EXPECT_EQ(n["use"]["y"].as<int>(), 2);
  // Nested aliases: 2^30 paths, each collection walked once.
  std::string text = "l0: &l0 [1, 2]\n";
  for (int i = 1; i <= 30; ++i)
    text.append("l")
        .append(std::to_string(i))
        .append(": &l")
        .append(std::to_string(i))
        .append(" [*l")
        .append(std::to_string(i - 1))
        .append(", *l")
        .append(std::to_string(i - 1))
        .append("]\n");
  EXPECT_TRUE(yaml::load(text, "d.yaml").IsMap());
  // A duplicate inside an anchored mapping is found where it is written.
  EXPECT_EQ(load_error("base: &b {x: 1, x: 2}\nuse: *b\n"),
            "d.yaml:1: base.x: duplicate key (first at line 1)");
}

TEST(YamlUtil, SyntaxErrorsAndTypedReadsNameTheFileLineAndKey) {
  EXPECT_EQ(load_error("a: [1, 2\n").rfind("d.yaml:", 0), 0u);
  EXPECT_NE(load_error("a: [1, 2\n").find(": yaml: "), std::string::npos);
  const yaml::Reader r("r.yaml");
  const YAML::Node n = yaml::load("i: 3\nf: x\nb: maybe\nv: [1, 2]\nc: -1\nl: []\n", "r.yaml");
  EXPECT_EQ(r.integer(n["i"], "i", 1, 4), 3);
  EXPECT_EQ(error_of<InvalidInput>([&] { r.integer(n["i"], "i", 4, 5); }),
            "r.yaml:1: i: must be in 4..5, got 3");
  EXPECT_EQ(error_of<InvalidInput>([&] { r.number(n["f"], "f"); }),
            "r.yaml:2: f: expected a number, got 'x'");
  EXPECT_EQ(error_of<InvalidInput>([&] { r.boolean(n["b"], "b"); }),
            "r.yaml:3: b: expected true or false, got 'maybe'");
  EXPECT_EQ(error_of<InvalidInput>([&] { r.vec3(n["v"], "v"); }),
            "r.yaml:4: v: expected a list of 3 numbers, got a list");
  EXPECT_EQ(error_of<InvalidInput>([&] { r.count(n["c"], "c"); }),
            "r.yaml:5: c: expected a non-negative integer, got '-1'");
  EXPECT_EQ(r.count(n["i"], "i"), 3u);
  EXPECT_EQ(error_of<InvalidInput>([&] { r.integers(n["l"], "l", 0, 9); }),
            "r.yaml:6: l: expected a non-empty list of integers, got a list");
  EXPECT_EQ(error_of<InvalidInput>([&] {
              r.keys(n, "", {"i", "f"});
            }),
            "r.yaml:3: b: unknown key (expected one of: i, f)");
}

}  // namespace
}  // namespace vox::harness
