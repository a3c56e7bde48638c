// SPDX-License-Identifier: GPL-3.0-or-later
// The run and the merge: which cells to compute (shard, resume), in which order (one scene
// state at a time), and what is written when. The parts live by job: scene_state (what is
// loaded and cached per scene), cell (one cell -> one row), table (cells.csv), report
// (summary.md, panels, plots), sweep_dir (the folder: shards, meta.json, resume, merge checks).
#include "runner.hpp"

#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>

#include "build_info.hpp"
#include "cell.hpp"
#include "report.hpp"
#include "run_info.hpp"
#include "scene_state.hpp"
#include "slurm.hpp"
#include "sweep_dir.hpp"
#include "text_util.hpp"
#include "vox/core/error.hpp"
#include "vox/core/file.hpp"

namespace vox::harness {

namespace fs = std::filesystem;
using cli::Stopwatch;

namespace {

SweepMeta sweep_meta(const Config& cfg, std::size_t cells, Shard shard,
                     std::vector<double> totals = {}) {
  return {cfg.name, "experiment", cfg.description, cfg.source,
          cfg.text, cells,        shard,           std::move(totals)};
}

/// Remove the files of images/ and ray_pairs/ named by a cell key ("<16 hex digits>." or
/// "<16 hex digits>-") that is not a key of `cells`: what a run with other inputs left (the
/// key covers the inputs, so a changed cell writes its files under a new name).
void remove_orphans(const fs::path& out, const std::vector<Cell>& cells) {
  std::set<std::string> keys;
  for (const auto& c : cells) keys.insert(c.key);
  for (const char* sub : {"images", "ray_pairs"}) {
    std::error_code ec;
    if (!fs::is_directory(out / sub, ec)) continue;
    std::vector<fs::path> doomed;
    for (const auto& e : fs::directory_iterator(out / sub, ec)) {
      const std::string n = e.path().filename().string();
      if (n.size() < 17 || (n[16] != '.' && n[16] != '-') ||
          n.find_first_not_of("0123456789abcdef") < 16)
        continue;
      if (!keys.count(n.substr(0, 16))) doomed.push_back(e.path());
    }
    for (const auto& p : doomed) fs::remove(p, ec);
  }
}

}  // namespace

// --- run ------------------------------------------------------------------------------------

RunReport run_experiment(const Config& cfg, const RunOptions& opt) {
  const Shard shard{opt.shard_index, opt.shard_count};
  shard.check();
  Stopwatch total;
  RunReport rep;
  rep.notes = cfg.notes;
  const std::vector<Cell> all = expand(cfg);
  // The cells of the I-th of N balanced shards (by resolution^3: slurm.hpp, cell_weights).
  const std::vector<double> weights = cell_weights(all);
  std::vector<const Cell*> mine;
  for (const std::size_t i : shard.items(weights)) mine.push_back(&all[i]);
  rep.cells = mine.size();
  fs::create_directories(opt.out);
  const std::vector<std::string> header = header_of(cfg);
  if (const std::size_t n = remove_stale_temporaries(opt.out))
    rep.notes.push_back("removed " + std::to_string(n) + " temporary file" + (n > 1 ? "s" : "") +
                        " of an interrupted run from " + opt.out.string());

  // Resume: rows already in cells.csv, by cell key (which covers everything a row depends on:
  // config.hpp, Cell::key).
  std::map<std::string, std::vector<std::string>> done;
  const fs::path csv = opt.out / "cells.csv";
  const bool same = same_build(read_meta(opt.out));
  if (!opt.force && fs::is_regular_file(csv) && !same)
    rep.notes.push_back(csv.string() +
                        " was written by another build of vox: recomputing every cell");
  if (!opt.force && fs::is_regular_file(csv) && same) {
    const Table old = read_csv(csv);
    if (old.header == header) {
      const int k = old.column("cell_key");
      for (const auto& r : old.rows) done[r[k]] = r;
    } else {
      rep.notes.push_back(csv.string() + " has other columns: recomputing every cell");
    }
  }
  Table table;
  table.header = header;
  std::map<std::size_t, std::vector<std::string>> rows;  // by cell index
  for (const Cell* c : mine)
    if (auto it = done.find(c->key); it != done.end()) {
      auto r = it->second;
      r[0] = std::to_string(c->index);
      rows[c->index] = std::move(r);
    }
  auto flush = [&]() {
    table.rows.clear();
    for (const auto& [i, r] : rows) table.rows.push_back(r);
    write_file_atomic(csv, to_csv(table));
  };
  // cells.csv holds only reusable rows before meta.json names this build: a run killed in
  // between cannot leave rows of another build under this build's stamp.
  flush();
  write_meta(opt.out, sweep_meta(cfg, all.size(), shard,
                                 shard.sharded() ? shard_totals(weights, shard.count)
                                                 : std::vector<double>{}));

  // SIGINT / SIGTERM (install_interrupt_cleanup) end the run after the current cell: every
  // finished cell is in cells.csv (and no image is half-written).
  std::optional<DeferInterrupts> defer(std::in_place);
  Progress progress(mine.size(), opt.progress);
  std::unique_ptr<SceneState> st;
  const CellContext ctx{cfg, header, opt.out};
  Stopwatch work;
  std::size_t k = 0;
  for (const Cell* c : mine) {
    ++k;
    if (rows.count(c->index)) {
      ++rep.skipped;
      continue;
    }
    progress.cell(k - 1, c->label, rep.computed, work.seconds());
    try {
      const std::string sk = scene_key(*c);
      if (!st || st->key != sk) {
        st.reset();
        st = build_scene(cfg, *c);
        st->key = sk;
      }
      rows[c->index] = run_cell(ctx, *st, *c);
    } catch (const Error& e) {
      progress.done();
      throw InvalidInput(cfg.name + ": cell " + std::to_string(c->index) + " (" + c->label +
                         "): " + e.what());
    }
    ++rep.computed;
    flush();
    if (interrupt_requested()) {
      progress.done();
      finish_interrupt();  // ends the program (status 128 + signal)
    }
  }
  defer.reset();
  finish_interrupt();  // a signal during the last cell
  progress.cell(mine.size(), "done", rep.computed, work.seconds());
  progress.done();
  if (!shard.sharded()) {
    remove_orphans(opt.out, all);
    finish_report(cfg, table, opt.out, opt.plots, rep.notes);
  }
  rep.seconds = total.seconds();
  return rep;
}

// --- merge ----------------------------------------------------------------------------------

void merge_shards(const fs::path& out, const std::vector<fs::path>& dirs, bool plots) {
  const MetaRecord first = check_shards(dirs);
  const std::size_t cells = *first.cells;
  Table merged;
  std::map<std::size_t, std::vector<std::string>> rows;
  std::map<std::size_t, std::pair<Shard, fs::path>> from;  // the shard folder of each row
  for (const auto& d : dirs) {
    const Table tab = read_csv(d / "cells.csv");
    const std::optional<MetaRecord> meta = read_meta(d);
    const std::optional<Shard> shard =
        meta && meta->shard ? Shard::parse(*meta->shard) : std::optional<Shard>();
    if (merged.header.empty())
      merged.header = tab.header;
    else if (tab.header != merged.header)
      throw InvalidInput("merge: " + (d / "cells.csv").string() + " has other columns");
    const int ci = tab.column("cell");
    for (const auto& r : tab.rows) {
      const std::size_t i = std::stoul(r[ci]);
      if (!rows.emplace(i, r).second)
        throw InvalidInput("merge: cell " + r[ci] + " appears in two shards");
      if (shard) from[i] = {*shard, d};
    }
  }
  check_complete(
      cells, [&](std::size_t i) { return rows.count(i) > 0; }, "cells",
      [](std::size_t i) { return std::to_string(i); });
  // The config as the shards recorded it (files are not needed any more).
  const std::string& source = *first.config_source;
  fs::path base = fs::path(source).parent_path();
  if (source.rfind("builtin:", 0) == 0 || base.empty())
    base = fs::path(VOX_HARNESS_SOURCE_DIR) / "experiments" / "configs";
  Config cfg = parse_config(*first.config, source, base);
  // Every row of a shard folder is a cell of that balanced shard (not, e.g., of a vox that
  // cut shards otherwise).
  const std::vector<Cell> all = expand(cfg);
  std::map<int, std::vector<int>> owners;  // by shard count
  for (const auto& [i, sd] : from) {
    const auto& [shard, dir] = sd;
    auto it = owners.find(shard.count);
    if (it == owners.end())
      it = owners.emplace(shard.count, balanced_shards(cell_weights(all), shard.count)).first;
    if (i >= it->second.size() || it->second[i] != shard.index)
      throw InvalidInput("merge: " + (dir / "cells.csv").string() + ": cell " + std::to_string(i) +
                         " is not a cell of shard " + shard.label() +
                         " (shards of another assignment)");
  }
  for (auto& [i, r] : rows) merged.rows.push_back(r);
  fs::create_directories(out);
  // Files only now that every check passed: a refused merge copies nothing into OUT.
  for (const auto& d : dirs) {
    copy_subfolder(d, out, "ray_pairs");  // config key ray_pairs: the pair cells' files
    copy_subfolder(d, out, "images");
  }
  write_file_atomic(out / "cells.csv", to_csv(merged));
  write_meta(out, sweep_meta(cfg, cells, {}));
  std::vector<std::string> notes;
  finish_report(cfg, merged, out, plots, notes);
  for (const auto& n : notes) std::fprintf(stderr, "note: %s\n", n.c_str());
}

}  // namespace vox::harness
