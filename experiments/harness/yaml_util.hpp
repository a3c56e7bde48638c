// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// \file The one YAML reading layer of the experiment configs (config.cpp) and the conjecture
/// study configs (conjecture/sweep.cpp): loading (syntax errors and duplicate keys rejected)
/// and typed reads whose errors are one line, "<file>:<line>: <key>: <problem>"
/// (vox::InvalidInput).

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

#include "vox/core/grid.hpp"

namespace vox::harness::yaml {

/// 1-based line of a node (0 when unknown).
int line(const YAML::Node& node);
/// What a node is, for messages: "a list", "a mapping", "nothing" or the scalar in quotes.
std::string kind_name(const YAML::Node& node);

/// Parse `text` (named `file` in messages). yaml-cpp keeps the first of two equal keys of a
/// mapping silently; here any mapping, at any depth, with two equal scalar keys is an error.
/// \throws InvalidInput "<file>:<line>: yaml: <problem>" for a syntax error,
/// "<file>:<line>: <key>: duplicate key (first at line <n>)" for a duplicate (the line of the
/// second, the key's path as in the other messages, e.g. "grid.resolution", "cameras[0].fov").
YAML::Node load(const std::string& text, const std::string& file);

/// Typed reads of the nodes of one file; `key` is the node's path for messages.
class Reader {
 public:
  explicit Reader(std::string file) : m_file(std::move(file)) {}
  const std::string& file() const { return m_file; }

  /// \throws InvalidInput "<file>:<line of node>: <key>: <problem>".
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key,
                         const std::string& problem) const;
  /// `map` is a mapping whose keys are all in `allowed` (else "unknown key (expected one of:
  /// ...)", at the key's line, named path.key).
  void keys(const YAML::Node& map, const std::string& path,
            const std::vector<std::string>& allowed) const;

  std::string string(const YAML::Node& node, const std::string& key) const;
  /// A finite number.
  double number(const YAML::Node& node, const std::string& key) const;
  /// A finite number > 0.
  double positive(const YAML::Node& node, const std::string& key) const;
  int integer(const YAML::Node& node, const std::string& key) const;
  /// An integer in [lo, hi] ("must be in lo..hi, got v").
  int integer(const YAML::Node& node, const std::string& key, int lo, int hi) const;
  /// An integer >= 0 (up to 2^64 - 1).
  std::uint64_t count(const YAML::Node& node, const std::string& key) const;
  bool boolean(const YAML::Node& node, const std::string& key) const;
  /// [x, y, z], finite.
  Vec3 vec3(const YAML::Node& node, const std::string& key) const;
  /// A non-empty list of integers, each in [lo, hi].
  std::vector<int> integers(const YAML::Node& node, const std::string& key, int lo, int hi) const;
  /// A scalar or a list: the list's elements (an empty list or no value is an error).
  std::vector<YAML::Node> items(const YAML::Node& node, const std::string& key) const;

 private:
  std::string m_file;
};

}  // namespace vox::harness::yaml
