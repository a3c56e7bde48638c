// SPDX-License-Identifier: GPL-3.0-or-later
#include "sweep_dir.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <set>
#include <thread>
#include <utility>

#include "build_info.hpp"
#include "config.hpp"
#include "run_info.hpp"
#include "vox/core/error.hpp"
#include "vox/core/file.hpp"

namespace vox::harness {

namespace fs = std::filesystem;

// --- shards ---------------------------------------------------------------------------------

std::string Shard::label() const {
  return sharded() ? std::to_string(index) + "/" + std::to_string(count) : "";
}

std::string Shard::folder() const {
  return sharded() ? "shard-" + std::to_string(index) + "-of-" + std::to_string(count) : "";
}

std::optional<Shard> Shard::parse(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return std::nullopt;
  auto number = [](const std::string& digits) -> std::optional<int> {
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    return std::stoi(digits);
  };
  const auto i = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (!i || !n || *n < 1 || *i >= *n) return std::nullopt;
  return Shard{*i, *n};
}

void Shard::check() const {
  if (count < 1 || index < 0 || index >= count)
    throw InvalidInput("--shard " + std::to_string(index) + "/" + std::to_string(count) +
                       ": expected I/N with 0 <= I < N");
}

std::vector<std::size_t> Shard::items(const std::vector<double>& weights) const {
  check();
  std::vector<std::size_t> mine;
  if (!sharded()) {
    mine.resize(weights.size());
    for (std::size_t i = 0; i < mine.size(); ++i) mine[i] = i;
    return mine;
  }
  const std::vector<int> owner = balanced_shards(weights, count);
  for (std::size_t i = 0; i < owner.size(); ++i)
    if (owner[i] == index) mine.push_back(i);
  return mine;
}

std::vector<int> balanced_shards(const std::vector<double>& weights, int count) {
  if (count < 1) throw InvalidInput("shards: the count must be at least 1");
  std::vector<std::size_t> order(weights.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (!(weights[i] > 0) || !std::isfinite(weights[i]))
      throw InvalidInput("shards: item " + std::to_string(i) + " has weight " +
                         std::to_string(weights[i]) + " (expected a finite weight > 0)");
    order[i] = i;
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return weights[a] > weights[b]; });
  // Min-heap of (total, shard): the least loaded shard, the lower index on equal totals.
  using Load = std::pair<double, int>;
  std::priority_queue<Load, std::vector<Load>, std::greater<Load>> heap;
  for (int s = 0; s < count; ++s) heap.push({0.0, s});
  std::vector<int> owner(weights.size(), 0);
  for (const std::size_t i : order) {
    auto [total, s] = heap.top();
    heap.pop();
    owner[i] = s;
    heap.push({total + weights[i], s});
  }
  return owner;
}

std::vector<double> shard_totals(const std::vector<double>& weights, int count) {
  const std::vector<int> owner = balanced_shards(weights, count);
  std::vector<double> totals(static_cast<std::size_t>(count), 0.0);
  for (std::size_t i = 0; i < owner.size(); ++i)
    totals[static_cast<std::size_t>(owner[i])] += weights[i];
  return totals;
}

// --- meta.json ------------------------------------------------------------------------------

std::string meta_json(const SweepMeta& m) {
  nlohmann::ordered_json j;
  j["name"] = m.name;
  j["kind"] = m.kind;
  j["description"] = m.description;
  j["config_source"] = m.source;
  j["config_hash"] = hex64(fnv1a64(m.text));
  j["cells"] = m.cells;
  if (m.shard.sharded()) j["shard"] = m.shard.label();
  if (m.shard.sharded() && !m.shard_totals.empty()) {
    j["shard_weight"] = m.shard_totals[static_cast<std::size_t>(m.shard.index)];
    j["shard_weights"] = m.shard_totals;
  }
  j["git_revision"] = git_revision();
  j["build"] = build_stamp();
  nlohmann::ordered_json versions = nlohmann::ordered_json::object();
  for (const auto& [name, version] :
       std::vector<std::pair<std::string, std::string>>{VOX_HARNESS_VERSIONS})
    versions[name] = version;
  j["versions"] = versions;
  j["machine"] = {{"uname", machine_uname()}, {"nproc", std::thread::hardware_concurrency()}};
  j["config"] = m.text;
  j["date"] = utc_date();
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void write_meta(const fs::path& dir, const SweepMeta& meta) {
  write_file_atomic(dir / "meta.json", meta_json(meta));
}

std::optional<MetaRecord> read_meta(const fs::path& dir) {
  const fs::path f = dir / "meta.json";
  if (!fs::is_regular_file(f)) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(slurp(f));
  } catch (const nlohmann::json::parse_error& e) {
    throw IoError(f.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw IoError(f.string() + ": expected a JSON object");
  auto str = [&](const char* key) -> std::optional<std::string> {
    const auto it = j.find(key);
    if (it == j.end()) return std::nullopt;
    if (!it->is_string()) throw IoError(f.string() + ": " + key + ": expected a string");
    return it->get<std::string>();
  };
  MetaRecord r;
  r.name = str("name");
  r.kind = str("kind");
  r.config = str("config");
  r.config_source = str("config_source");
  r.config_hash = str("config_hash");
  r.shard = str("shard");
  r.build = str("build");
  if (const auto it = j.find("cells"); it != j.end()) {
    if (!it->is_number_unsigned())
      throw IoError(f.string() + ": cells: expected a count, got " + it->dump());
    r.cells = it->get<std::size_t>();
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

// --- temporary files ------------------------------------------------------------------------

namespace {

/// `NAME.tmp-XXXXXX` (mkstemp: six characters) or `NAME.tmp.DIGITS`.
bool is_temporary_name(const std::string& n) {
  const auto dash = n.rfind(".tmp-");
  if (dash != std::string::npos && dash > 0 && n.size() == dash + 5 + 6) return true;
  const auto dot = n.rfind(".tmp.");
  return dot != std::string::npos && dot > 0 && n.size() > dot + 5 &&
         n.find_first_not_of("0123456789", dot + 5) == std::string::npos;
}

}  // namespace

std::size_t remove_stale_temporaries(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> doomed;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it.depth() >= 2) it.disable_recursion_pending();
    if (it->is_regular_file(ec) && is_temporary_name(it->path().filename().string()))
      doomed.push_back(it->path());
  }
  for (const auto& p : doomed)
    if (fs::remove(p, ec)) ++n;
  return n;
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
