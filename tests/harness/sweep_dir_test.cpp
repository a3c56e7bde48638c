// SPDX-License-Identifier: GPL-3.0-or-later
// The sweep folder shared by `vox run` and `vox conjecture` (sweep_dir.hpp): the one --shard
// parser against a table of hand-made values, meta.json read back with nlohmann::json (both
// kinds write the same keys), and the checks of a merge.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "support/files.hpp"
#include "sweep_dir.hpp"
#include "vox/core/error.hpp"

namespace vox::harness {
namespace {

namespace fs = std::filesystem;
using test::error_of;
using test::TempDir;

TEST(SweepDirShard, ParseAcceptsExactlyIOverNWithIBelowN) {
  struct Case {
    const char* text;
    int index, count;  // count 0: rejected
  };
  const Case cases[] = {
      {"0/1", 0, 1},     {"0/4", 0, 4},   {"3/4", 3, 4},   {"12/400", 12, 400},
      {"007/10", 7, 10}, {"4/4", 0, 0},   {"5/4", 0, 0},   {"0/0", 0, 0},
      {"-1/4", 0, 0},    {"1/-4", 0, 0},  {"+1/4", 0, 0},  {"1", 0, 0},
      {"", 0, 0},        {"/", 0, 0},     {"1/", 0, 0},    {"/4", 0, 0},
      {"1/2/3", 0, 0},   {" 1/4", 0, 0},  {"1/4 ", 0, 0},  {"a/4", 0, 0},
      {"1/4x", 0, 0},    {"1.0/4", 0, 0}, {"0x1/4", 0, 0}, {"1/99999999999", 0, 0}};
  for (const Case& c : cases) {
    const auto s = Shard::parse(c.text);
    if (c.count == 0) {
      EXPECT_FALSE(s) << "'" << c.text << "' accepted";
      continue;
    }
    ASSERT_TRUE(s) << "'" << c.text << "' rejected";
    EXPECT_EQ(s->index, c.index) << c.text;
    EXPECT_EQ(s->count, c.count) << c.text;
  }
}

TEST(SweepDirShard, OwnershipLabelAndFolder) {
  const Shard whole;
  EXPECT_FALSE(whole.sharded());
  EXPECT_EQ(whole.label(), "");
  EXPECT_EQ(whole.folder(), "");
  // Every item belongs to exactly one of the shards of 3, as balanced_shards says.
  const Shard s[] = {{0, 3}, {1, 3}, {2, 3}};
  std::vector<double> w;
  for (int i = 0; i < 30; ++i) w.push_back(1 + (i * 7) % 5);
  const std::vector<int> owner = balanced_shards(w, 3);
  std::vector<int> owners(30, 0);
  for (int k = 0; k < 3; ++k)
    for (const std::size_t i : s[k].items(w)) {
      ++owners[i];
      EXPECT_EQ(owner[i], k) << i;
    }
  for (std::size_t i = 0; i < 30; ++i) EXPECT_EQ(owners[i], 1) << i;
  EXPECT_EQ(whole.items(w).size(), 30u);
  EXPECT_EQ(s[1].label(), "1/3");
  EXPECT_EQ(s[1].folder(), "shard-1-of-3");
  EXPECT_NE(error_of<InvalidInput>([] {
              Shard{3, 3}.check();
            }).find("--shard 3/3"),
            std::string::npos);
}

/// The top-level keys of a meta.json, parsed.
std::set<std::string> keys_of(const std::string& text) {
  std::set<std::string> k;
  const nlohmann::json j = nlohmann::json::parse(text);
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

TEST(SweepDirMeta, BothKindsWriteTheSameKeysAndReadBack) {
  const std::string text = "name: x\ndescription: \"quote \\\" and\\nnewline\"\n";
  const SweepMeta run{"x", "experiment", "a \"run\"\nwith a newline", "cfg/x.yaml", text, 8, {},
                      {}};
  const SweepMeta conj{"c", "conjecture", "", "c.yaml", "kind: conjecture\n", 12504, {1, 4}, {}};
  const std::string a = meta_json(run), b = meta_json(conj);
  std::set<std::string> want = {"name",        "kind",    "description",  "config_source",
                                "config_hash", "cells",   "git_revision", "build",
                                "versions",    "machine", "config",       "date"};
  EXPECT_EQ(keys_of(a), want);
  want.insert("shard");
  EXPECT_EQ(keys_of(b), want);
  const auto ja = nlohmann::json::parse(a);
  EXPECT_EQ(ja["config"], text);
  EXPECT_EQ(ja["description"], run.description);
  EXPECT_EQ(ja["cells"], 8);
  EXPECT_EQ(ja["kind"], "experiment");
  EXPECT_EQ(ja["config_hash"].get<std::string>().size(), 16u);
  EXPECT_TRUE(ja["versions"].contains("nlohmann_json"));
  EXPECT_TRUE(ja["machine"]["nproc"].is_number_unsigned());
  EXPECT_EQ(nlohmann::json::parse(b)["shard"], "1/4");

  TempDir dir("vox_sweep_dir");
  write_meta(dir.path(), conj);
  const auto r = read_meta(dir.path());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->name, "c");
  EXPECT_EQ(r->kind, "conjecture");
  EXPECT_EQ(r->config, "kind: conjecture\n");
  EXPECT_EQ(r->config_source, "c.yaml");
  EXPECT_EQ(r->shard, "1/4");
  EXPECT_EQ(r->cells, 12504u);
  EXPECT_TRUE(same_build(r));
  EXPECT_TRUE(same_sweep(r, conj));
  SweepMeta other = conj;
  other.shard = {2, 4};
  EXPECT_FALSE(same_sweep(r, other));
  other = conj;
  other.text += "seed: 2\n";
  EXPECT_FALSE(same_sweep(r, other));
  EXPECT_FALSE(read_meta(dir / "none"));
  EXPECT_FALSE(same_build(std::nullopt));
}

TEST(SweepDirMeta, ABrokenMetaJsonIsNamed) {
  TempDir dir("vox_sweep_dir");
  test::write_bytes(dir / "meta.json", "{\"cells\": 3,");
  const std::string m = error_of<IoError>([&] { read_meta(dir.path()); });
  EXPECT_EQ(m.rfind((dir / "meta.json").string() + ": not valid JSON", 0), 0u) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  test::write_bytes(dir / "meta.json", "{\"cells\": \"three\"}");
  EXPECT_NE(error_of<IoError>([&] { read_meta(dir.path()); }).find("cells: expected a count"),
            std::string::npos);
}

TEST(SweepDirMerge, ShardsMustShareOneConfigAndAppearOnce) {
  TempDir dir("vox_sweep_dir");
  const SweepMeta a{"x", "experiment", "", "x.yaml", "name: x\n", 4, {0, 2}, {}};
  SweepMeta b = a;
  b.shard = {1, 2};
  SweepMeta c = a;
  c.text = "name: y\n";
  for (const auto& [name, m] : {std::pair{"a", a}, {"b", b}, {"c", c}}) {
    fs::create_directories(dir / name);
    write_meta(dir / name, m);
  }
  const MetaRecord first = check_shards({dir / "a", dir / "b"});
  EXPECT_EQ(first.shard, "0/2");
  EXPECT_EQ(first.cells, 4u);
  EXPECT_NE(error_of<InvalidInput>([&] {
              check_shards({dir / "a", dir / "c"});
            }).find("comes from another config"),
            std::string::npos);
  EXPECT_NE(error_of<InvalidInput>([&] {
              check_shards({dir / "a", dir / "a"});
            }).find("shard 0/2 given twice"),
            std::string::npos);
  EXPECT_NE(error_of<InvalidInput>([&] {
              check_shards({dir / "a"}, std::string("0123"));
            }).find("expected 0123"),
            std::string::npos);
  EXPECT_NE(error_of<IoError>([&] { check_shards({dir / "none"}); }).find("not a shard folder"),
            std::string::npos);
  EXPECT_THROW(check_shards({}), InvalidInput);

  const std::string m = error_of<InvalidInput>([] {
    check_complete(
        5, [](std::size_t i) { return i != 1 && i != 3; }, "cells",
        [](std::size_t i) { return std::to_string(i); });
  });
  EXPECT_EQ(m, "merge: incomplete: 3 of 5 cells (missing: 1 3)");
  check_complete(
      2, [](std::size_t) { return true; }, "cells", [](std::size_t) { return std::string(); });
}

// An independent oracle for LPT: a plain loop over the items sorted by weight (stable), each
// going to the first shard of the smallest total.
std::vector<int> lpt_oracle(const std::vector<double>& w, int n) {
  std::vector<std::size_t> order(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return w[a] > w[b]; });
  std::vector<double> tot(static_cast<std::size_t>(n), 0);
  std::vector<int> owner(w.size());
  for (const auto i : order) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < tot.size(); ++k)
      if (tot[k] < tot[best]) best = k;
    owner[i] = static_cast<int>(best);
    tot[best] += w[i];
  }
  return owner;
}

TEST(SweepDirShard, BalancedShardsAreLongestFirstAndBalanced) {
  // Hand-made: weights 8, 1, 1, 4, 4, 1, 1 in 2 shards. Longest first: 8 -> 0; 4 -> 1; 4 -> 1
  // (4 < 8); then the 1s: index 1 -> 0 (8 = 8, lower shard), 2 -> 1, 5 -> 0, 6 -> 1.
  EXPECT_EQ(balanced_shards({8, 1, 1, 4, 4, 1, 1}, 2), (std::vector<int>{0, 0, 1, 1, 1, 0, 1}));
  EXPECT_EQ(shard_totals({8, 1, 1, 4, 4, 1, 1}, 2), (std::vector<double>{10, 10}));
  // The resolutions of a sweep (r^3 of 16, 24, 32 repeated): against the oracle, and within
  // the LPT bound (max <= mean + largest weight).
  std::vector<double> w;
  for (int i = 0; i < 301; ++i) w.push_back(std::pow(16.0 + 8 * (i % 3), 3));
  for (const int n : {1, 2, 3, 4, 7, 400}) {
    SCOPED_TRACE(n);
    EXPECT_EQ(balanced_shards(w, n), lpt_oracle(w, n));
    const std::vector<double> t = shard_totals(w, n);
    const double sum = std::accumulate(w.begin(), w.end(), 0.0);
    EXPECT_DOUBLE_EQ(std::accumulate(t.begin(), t.end(), 0.0), sum);
    EXPECT_LE(*std::max_element(t.begin(), t.end()), sum / n + 32.0 * 32 * 32);
  }
  // More shards than items: the extra shards are empty.
  EXPECT_EQ(balanced_shards({1, 2}, 3), (std::vector<int>{1, 0}));
  EXPECT_TRUE((Shard{2, 3}.items({1, 2}).empty()));
  EXPECT_THROW(balanced_shards({1, 0}, 2), InvalidInput);
  EXPECT_THROW(balanced_shards({1}, 0), InvalidInput);
}

}  // namespace
}  // namespace vox::harness
