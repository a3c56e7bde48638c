// SPDX-License-Identifier: GPL-3.0-or-later
// `vox conjecture [CONFIG]`: the conjecture study (docs/conjecture.md) as a resumable,
// shardable sweep; witnesses get rays6.ply / rays26.ply through the `vox visible` code path
// (load_scene + compute_view + to_ply), so the files are byte-identical to what
// `vox visible scene.vol CAMERA ...` writes inside the witness folder.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "conjecture/sweep.hpp"
#include "shard_option.hpp"
#include "slurm_option.hpp"
#include "visible.hpp"
#include "vox/io/points.hpp"
#include "vox/scene/load.hpp"

namespace vox::cli {

namespace fs = std::filesystem;

void write_witness_view(const fs::path& dir, const fs::path& out);         // cmd_view.cpp
void prepare_out_folder(const std::string& option, const fs::path& path);  // cmd_run.cpp
void merge_into(const std::string& option, const fs::path& out,
                const std::function<void()>& merge);  // cmd_run.cpp

namespace {

struct ConjArgs {
  std::string config, out;
  harness::Shard shard;
  std::vector<std::string> merge;
  bool force = false, quiet = false;
  SlurmArgs slurm;
};

fs::path find_config(const std::string& arg) {
  const std::string rel = "experiments/configs/conjecture/";
  if (arg.empty() || arg.find('/') == std::string::npos) {
    const std::string name = (arg.empty() ? std::string("canonical") : arg);
    if (fs::is_regular_file(arg) && !arg.empty()) return arg;
    if (const fs::path p = fs::path(rel) / (name + ".yaml"); fs::is_regular_file(p)) return p;
    if (const fs::path p = fs::path(VOX_CONJECTURE_SOURCE_DIR) / rel / (name + ".yaml");
        fs::is_regular_file(p))
      return p;
    throw IoError("conjecture config '" + name + "' not found (looked for " + rel + name +
                  ".yaml here and in the source tree)");
  }
  return arg;
}

/// rays6.ply and rays26.ply of a witness, as `vox visible` writes them when run in its folder.
void write_witness_rays(const conjecture::WitnessFiles& w, const conjecture::StudyConfig& cfg) {
  SceneArgs sa;
  sa.sources = {(w.dir / "scene.vol").string()};
  LoadedScene ls = load_scene(sa, false);
  ls.set_description("scene.vol");  // the argument `vox visible` gets inside the folder
  const auto sp = w.camera.find(' ');
  ViewArgs v;
  (w.camera.substr(0, sp) == "--ortho" ? v.ortho : v.persp) = w.camera.substr(sp + 1);
  v.criterion = cfg.criterion.name();
  v.normals = cfg.normals.name();
  for (const char* rays : {"6", "26"}) {
    v.rays = rays;
    const ViewResult r = compute_view(ls, v);
    const std::int32_t idx = [&] {
      for (std::size_t n = 0; n < r.points->size(); ++n)
        if (r.points->points[n] == w.point) return static_cast<std::int32_t>(n);
      return std::int32_t{-1};
    }();
    const PointState want = std::string(rays) == "6" ? w.state6 : w.state26;
    if (idx < 0 || r.visibility[static_cast<std::size_t>(idx)].state != want)
      throw InvalidInput(w.dir.string() +
                         ": `vox visible` decides the witness point differently "
                         "from the study (a bug)");
    write_points_ply(w.dir / (std::string("rays") + rays + ".ply"), to_ply(ls, r), true);
  }
  write_witness_view(w.dir, w.dir / "view.html");  // cmd_view.cpp
}

}  // namespace

Runner add_conjecture(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "conjecture",
      "Conjecture study: 6- vs 26-ray visibility on shape families, per surface class, with "
      "shrunk counterexamples (docs/conjecture.md)");
  auto a = std::make_shared<ConjArgs>();
  sub->add_option("config", a->config,
                  "Study config (YAML with 'kind: conjecture'), or a name in "
                  "experiments/configs/conjecture/ (default: canonical)");
  sub->add_option("--out", a->out,
                  "Output folder (default results/<name>/, a shard: results/<name>/shard-I-of-N/)");
  add_shard_option(*sub, a->shard,
                   "Run only the I-th of N balanced shards (shapes weighted by a cost model)");
  sub->add_option("--merge", a->merge,
                  "Join these shard folders into --out (default results/<name>/) instead of "
                  "running")
      ->expected(1, -1);
  sub->add_flag("--force", a->force, "Recompute shapes that are already finished");
  sub->add_flag("-q,--quiet", a->quiet, "No progress line");
  add_slurm_options(*sub, a->slurm);
  return [=]() {
    check_slurm_args(*sub, a->slurm);
    if (!a->slurm.dir.empty() && !a->merge.empty())
      throw UsageError("--slurm " + a->slurm.dir + ": not with --merge");
    for (const auto& m : a->merge)
      if (!m.empty() && m[0] == '-')
        throw UsageError("--merge " + m + ": a shard folder, not an option (put --merge last)");
    const fs::path path = find_config(a->config);
    const conjecture::StudyConfig cfg = conjecture::load_study_config(path);
    for (const auto& n : cfg.notes) std::printf("note: %s\n", n.c_str());
    if (!a->slurm.dir.empty()) {
      const std::vector<conjecture::ShapeSpec> shapes = conjecture::shape_list(cfg);
      harness::SlurmSweep sw;
      sw.kind = "conjecture";
      sw.name = cfg.name;
      sw.vox = vox_program();
      sw.config = fs::absolute(path).lexically_normal().string();
      sw.out = fs::absolute(a->out.empty() ? fs::path("results") / cfg.name : fs::path(a->out))
                   .lexically_normal();
      sw.weights = conjecture::shape_weights(shapes);
      int r = 0;
      for (const auto& s : shapes) r = std::max(r, s.resolution);
      GridSpec g;
      g.dims = {r + 2, r + 2, r + 2};
      sw.peak_bytes = estimate_memory(g, Storage::Dense);
      sw.weight_rule = "(resolution^3 + 8192) x a family factor (conjecture::shape_weights)";
      make_slurm_job(a->slurm, sw);
      return 0;
    }
    if (!a->merge.empty()) {
      const fs::path out = a->out.empty() ? fs::path("results") / cfg.name : fs::path(a->out);
      std::vector<fs::path> dirs(a->merge.begin(), a->merge.end());
      merge_into("--out", out, [&] {
        conjecture::merge_study(cfg, out, dirs, [cfg](const conjecture::WitnessFiles& w) {
          write_witness_rays(w, cfg);
        });
      });
      std::printf("merged %zu shard folders -> %s\n", dirs.size(), out.string().c_str());
      return 0;
    }
    conjecture::StudyOptions opt;
    opt.out =
        a->out.empty() ? fs::path("results") / cfg.name / a->shard.folder() : fs::path(a->out);
    opt.shard_index = a->shard.index;
    opt.shard_count = a->shard.count;
    opt.force = a->force;
    opt.progress = !a->quiet;
    prepare_out_folder("--out", opt.out);
    opt.witness_hook = [cfg](const conjecture::WitnessFiles& w) { write_witness_rays(w, cfg); };
    const conjecture::StudyReport rep = conjecture::run_study(cfg, opt);
    for (const auto& n : rep.notes)
      if (std::find(cfg.notes.begin(), cfg.notes.end(), n) == cfg.notes.end())
        std::printf("note: %s\n", n.c_str());
    std::printf(
        "%s: %zu shapes (%zu computed, %zu already finished), %zu cases, %zu witnesses in "
        "%.1f s%s -> %s\n",
        cfg.name.c_str(), rep.shapes, rep.computed, rep.skipped, rep.cases, rep.witnesses,
        rep.seconds, rep.stopped_by_time ? " (stopped by the time budget; re-run to resume)" : "",
        opt.out.string().c_str());
    return 0;
  };
}

}  // namespace vox::cli
