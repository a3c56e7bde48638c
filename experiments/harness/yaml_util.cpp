// SPDX-License-Identifier: GPL-3.0-or-later
#include "yaml_util.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "vox/core/error.hpp"

namespace vox::harness::yaml {

int line(const YAML::Node& n) {
  return n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
}

std::string kind_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Null:
      return "nothing";
    default:
      return "'" + n.Scalar() + "'";
  }
}

namespace {

/// Depth-first over the collections, each once: an alias (*name) is the node of its anchor
/// (same text position), so it is not walked again (no blow-up by nested aliases).
void check_duplicates(const YAML::Node& n, const std::string& path, const std::string& file,
                      std::set<std::pair<int, int>>& seen) {
  if (!n.IsMap() && !n.IsSequence()) return;
  if (!seen.insert({n.Mark().pos, static_cast<int>(n.Type())}).second) return;
  if (n.IsSequence()) {
    std::size_t i = 0;
    for (const auto& e : n) check_duplicates(e, path + "[" + std::to_string(i++) + "]", file, seen);
    return;
  }
  std::map<std::string, int> first;  // key scalar -> its line
  for (const auto& kv : n) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
    const std::string sub = path.empty() ? k : path + "." + k;
    if (kv.first.IsScalar()) {
      const auto [it, fresh] = first.emplace(k, line(kv.first));
      if (!fresh)
        throw InvalidInput(file + ":" + std::to_string(line(kv.first)) + ": " + sub +
                           ": duplicate key (first at line " + std::to_string(it->second) + ")");
    }
    check_duplicates(kv.second, sub, file, seen);
  }
}

}  // namespace

YAML::Node load(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(file + ":" + std::to_string(e.mark.line + 1) + ": yaml: " + e.msg);
  }
  std::set<std::pair<int, int>> seen;
  check_duplicates(root, "", file, seen);
  return root;
}

void Reader::fail(const YAML::Node& n, const std::string& key, const std::string& problem) const {
  throw InvalidInput(m_file + ":" + std::to_string(line(n)) + ": " + key + ": " + problem);
}

void Reader::keys(const YAML::Node& map, const std::string& path,
                  const std::vector<std::string>& allowed) const {
  if (!map.IsMap()) fail(map, path, "expected a mapping, got " + kind_name(map));
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(it->first, path.empty() ? k : path + "." + k,
           "unknown key (expected one of: " + list + ")");
    }
  }
}

std::string Reader::string(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) fail(n, key, "expected a string, got " + kind_name(n));
  return n.Scalar();
}

double Reader::number(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) fail(n, key, "expected a number, got " + kind_name(n));
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(n, key, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(n, key, "expected a finite number, got '" + n.Scalar() + "'");
  return v;
}

double Reader::positive(const YAML::Node& n, const std::string& key) const {
  const double v = number(n, key);
  if (!(v > 0)) fail(n, key, "must be > 0, got " + n.Scalar());
  return v;
}

int Reader::integer(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) fail(n, key, "expected an integer, got " + kind_name(n));
  try {
    return n.as<int>();
  } catch (const YAML::Exception&) {
    fail(n, key, "expected an integer, got '" + n.Scalar() + "'");
  }
}

int Reader::integer(const YAML::Node& n, const std::string& key, int lo, int hi) const {
  const int v = integer(n, key);
  if (v < lo || v > hi)
    fail(n, key,
         "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + n.Scalar());
  return v;
}

std::uint64_t Reader::count(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) fail(n, key, "expected a non-negative integer, got " + kind_name(n));
  const std::string& s = n.Scalar();
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
    fail(n, key, "expected a non-negative integer, got '" + s + "'");
  try {
    return n.as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    fail(n, key, "expected a non-negative integer, got '" + s + "'");
  }
}

bool Reader::boolean(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) fail(n, key, "expected true or false, got " + kind_name(n));
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(n, key, "expected true or false, got '" + n.Scalar() + "'");
  }
}

Vec3 Reader::vec3(const YAML::Node& n, const std::string& key) const {
  if (!n.IsSequence() || n.size() != 3)
    fail(n, key, "expected a list of 3 numbers, got " + kind_name(n));
  return Vec3(number(n[0], key + "[0]"), number(n[1], key + "[1]"), number(n[2], key + "[2]"));
}

std::vector<int> Reader::integers(const YAML::Node& n, const std::string& key, int lo,
                                  int hi) const {
  if (!n.IsSequence() || n.size() == 0)
    fail(n, key, "expected a non-empty list of integers, got " + kind_name(n));
  std::vector<int> v;
  for (const auto& x : n) v.push_back(integer(x, key, lo, hi));
  return v;
}

std::vector<YAML::Node> Reader::items(const YAML::Node& n, const std::string& key) const {
  std::vector<YAML::Node> out;
  if (n.IsSequence()) {
    for (const auto& e : n) out.push_back(e);
    if (out.empty()) fail(n, key, "empty list");
  } else if (n.IsNull()) {
    fail(n, key, "missing value");
  } else {
    out.push_back(n);
  }
  return out;
}

}  // namespace vox::harness::yaml
