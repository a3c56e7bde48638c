// SPDX-License-Identifier: GPL-3.0-or-later
#include "sweep_dir.hpp"

#include <set>

#include "build_info.hpp"
#include "config.hpp"
#include "run_info.hpp"
#include "text_util.hpp"
#include "vox/core/error.hpp"
#include "vox/core/file.hpp"

namespace vox::harness {

namespace fs = std::filesystem;
using cli::json_str;

// --- shards ---------------------------------------------------------------------------------

std::string Shard::label() const {
  return sharded() ? std::to_string(index) + "/" + std::to_string(count) : "";
}

std::string Shard::folder() const {
  return sharded() ? "shard-" + std::to_string(index) + "-of-" + std::to_string(count) : "";
}

void Shard::check() const {
  if (count < 1 || index < 0 || index >= count)
    throw InvalidInput("--shard " + std::to_string(index) + "/" + std::to_string(count) +
                       ": expected I/N with 0 <= I < N");
}

// --- meta.json ------------------------------------------------------------------------------

std::string meta_json(const SweepMeta& m) {
  std::string s = "{\n";
  auto kv = [&](const std::string& k, const std::string& raw) {
    s += "  " + json_str(k) + ": " + raw + ",\n";
  };
  kv("name", json_str(m.name));
  kv("kind", json_str(m.kind));
  kv("description", json_str(m.description));
  kv("config_source", json_str(m.source));
  kv("config_hash", json_str(hex64(fnv1a64(m.text))));
  kv("cells", std::to_string(m.cells));
  if (m.shard.sharded()) kv("shard", json_str(m.shard.label()));
  kv("git_revision", json_str(git_revision()));
  kv("build", json_str(build_stamp()));
  kv("versions", VOX_HARNESS_VERSIONS_JSON);
  kv("machine", machine_json());
  kv("config", json_str(m.text));
  s += "  \"date\": " + json_str(utc_date()) + "\n}\n";
  return s;
}

void write_meta(const fs::path& dir, const SweepMeta& meta) {
  write_file_atomic(dir / "meta.json", meta_json(meta));
}

std::optional<MetaRecord> read_meta(const fs::path& dir) {
  const fs::path f = dir / "meta.json";
  if (!fs::is_regular_file(f)) return std::nullopt;
  const std::string text = slurp(f);
  MetaRecord r;
  r.name = meta_field(text, "name");
  r.kind = meta_field(text, "kind");
  r.config = meta_field(text, "config");
  r.config_source = meta_field(text, "config_source");
  r.config_hash = meta_field(text, "config_hash");
  r.shard = meta_field(text, "shard");
  r.build = meta_field(text, "build");
  if (const auto n = meta_field(text, "cells")) {
    try {
      r.cells = std::stoul(*n);
    } catch (const std::logic_error&) {
      throw IoError(f.string() + ": cells: expected a count, got '" + *n + "'");
    }
  }
  return r;
}

bool same_build(const std::optional<MetaRecord>& previous) {
  return previous && previous->build == build_stamp();
}

bool same_sweep(const std::optional<MetaRecord>& previous, const SweepMeta& meta) {
  return same_build(previous) && previous->config_hash == hex64(fnv1a64(meta.text)) &&
         previous->shard.value_or("") == meta.shard.label();
}

// --- merge ----------------------------------------------------------------------------------

MetaRecord check_shards(const std::vector<fs::path>& dirs,
                        const std::optional<std::string>& expected_hash) {
  if (dirs.empty()) throw InvalidInput("merge: no shard folder given");
  std::optional<MetaRecord> first;
  std::string hash = expected_hash.value_or("");
  std::set<std::string> shards;
  for (const auto& d : dirs) {
    const auto m = read_meta(d);
    if (!m) throw IoError((d / "meta.json").string() + ": not found (not a shard folder)");
    if (!m->config || !m->config_source || !m->config_hash || !m->cells)
      throw IoError((d / "meta.json").string() + ": missing config fields");
    if (hash.empty()) hash = *m->config_hash;
    if (*m->config_hash != hash)
      throw InvalidInput("merge: " + d.string() + " comes from another config (hash " +
                         *m->config_hash + ", expected " + hash + ")");
    if (m->shard && !shards.insert(*m->shard).second)
      throw InvalidInput("merge: shard " + *m->shard + " given twice (" + d.string() + ")");
    if (!first) first = m;
  }
  return *first;
}

void check_complete(std::size_t total, const std::function<bool(std::size_t)>& have,
                    const std::string& unit,
                    const std::function<std::string(std::size_t)>& describe) {
  std::size_t found = 0, shown = 0;
  std::string missing;
  for (std::size_t i = 0; i < total; ++i) {
    if (have(i)) {
      ++found;
    } else if (shown++ < 10) {
      missing.append(" ").append(describe(i));
    }
  }
  if (found != total)
    throw InvalidInput("merge: incomplete: " + std::to_string(found) + " of " +
                       std::to_string(total) + " " + unit + " (missing:" + missing + ")");
}

void copy_subfolder(const fs::path& from, const fs::path& to, const std::string& sub) {
  if (!fs::is_directory(from / sub)) return;
  fs::create_directories(to / sub);
  for (const auto& e : fs::directory_iterator(from / sub))
    if (e.is_regular_file())
      fs::copy_file(e.path(), to / sub / e.path().filename(), fs::copy_options::overwrite_existing);
}

}  // namespace vox::harness
