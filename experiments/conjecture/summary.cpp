// SPDX-License-Identifier: GPL-3.0-or-later
// summary.md of a conjecture study, made from its CSV files only (so a merge of shards and an
// unsharded run write the same text).

#include <algorithm>
#include <map>
#include <set>

#include "../harness/runner.hpp"
#include "sweep.hpp"

namespace vox::conjecture {

namespace fs = std::filesystem;
using harness::Table;

namespace {

struct Agg {
  std::size_t shapes = 0, cases = 0, surface = 0, tested = 0;
  std::size_t leak_inside = 0, leak_surface = 0, blocked26 = 0, disagreeing_cases = 0;
  std::size_t cube_cases = 0, e6c = 0, e26c = 0, r6c = 0, r26c = 0, exc = 0;
  std::size_t mesh_cases = 0, e6m = 0, e26m = 0, r6m = 0, r26m = 0, exm = 0;
  std::size_t ortho = 0, persp = 0;
  double seconds = 0;
  std::set<int> res;
  std::size_t dis() const { return leak_inside + leak_surface + blocked26; }
};

std::size_t u(const std::string& s) {
  return s.empty() ? 0 : std::stoul(s);
}

std::string pct(std::size_t a, std::size_t b) {
  if (!b) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g %%",
                100.0 * static_cast<double>(a) / static_cast<double>(b));
  return buf;
}

}  // namespace

std::string study_summary(const StudyConfig& cfg, const fs::path& dir) {
  const Table shapes = harness::read_csv(dir / "shapes.csv");
  const Table cases = harness::read_csv(dir / "cases.csv");
  const Table wit = fs::is_regular_file(dir / "witnesses.csv")
                        ? harness::read_csv(dir / "witnesses.csv")
                        : Table{};
  auto col = [](const Table& t, const char* n) {
    const int c = t.column(n);
    if (c < 0) throw InvalidInput(std::string("summary: column '") + n + "' missing");
    return static_cast<std::size_t>(c);
  };
  std::map<std::string, Agg> by;
  std::map<std::string, std::map<std::string, std::size_t>> fam;  // family -> class -> shapes
  std::set<std::string> families;
  double seconds = 0;
  for (const auto& r : shapes.rows) {
    Agg& a = by[r[col(shapes, "class")]];
    ++a.shapes;
    a.res.insert(std::stoi(r[col(shapes, "res")]));
    a.seconds += std::stod(r[col(shapes, "time_s")]);
    seconds += std::stod(r[col(shapes, "time_s")]);
    ++fam[r[col(shapes, "family")]][r[col(shapes, "class")]];
    families.insert(r[col(shapes, "family")]);
  }
  for (const auto& r : cases.rows) {
    Agg& a = by[r[col(cases, "class")]];
    ++a.cases;
    (r[col(cases, "projection")] == "persp" ? a.persp : a.ortho)++;
    a.surface += u(r[col(cases, "surface")]);
    a.tested += u(r[col(cases, "tested")]);
    const std::size_t li = u(r[col(cases, "leak_inside")]), ls = u(r[col(cases, "leak_surface")]),
                      b = u(r[col(cases, "blocked26")]);
    a.leak_inside += li, a.leak_surface += ls, a.blocked26 += b;
    a.disagreeing_cases += (li + ls + b) > 0;
    ++a.cube_cases;
    a.exc += u(r[col(cases, "exact_cubes")]);
    a.e6c += u(r[col(cases, "err6_cubes")]), a.e26c += u(r[col(cases, "err26_cubes")]);
    a.r6c += u(r[col(cases, "right6_cubes")]), a.r26c += u(r[col(cases, "right26_cubes")]);
    if (!r[col(cases, "exact_mesh")].empty()) {
      ++a.mesh_cases;
      a.exm += u(r[col(cases, "exact_mesh")]);
      a.e6m += u(r[col(cases, "err6_mesh")]), a.e26m += u(r[col(cases, "err26_mesh")]);
      a.r6m += u(r[col(cases, "right6_mesh")]), a.r26m += u(r[col(cases, "right26_mesh")]);
    }
  }
  // Witnesses per class, smallest first.
  std::map<std::string, std::vector<std::pair<std::size_t, std::string>>> wits;
  std::map<std::string, std::map<std::string, std::pair<std::size_t, std::string>>> smallest;
  for (const auto& r : wit.rows) {
    const std::size_t v = u(r[col(wit, "voxels_after")]);
    const std::string id = r[col(wit, "witness")], cls = r[col(wit, "class")],
                      kind = r[col(wit, "kind")];
    wits[cls].push_back({v, id});
    auto& s = smallest[cls][kind];
    if (s.second.empty() || v < s.first) s = {v, id};
  }
  for (auto& [c, v] : wits) std::sort(v.begin(), v.end());

  std::size_t total_cases = 0, total_points = 0;
  for (const auto& [c, a] : by) total_cases += a.cases, total_points += a.tested;
  const std::size_t planned = shape_list(cfg).size();
  std::string s;
  s += "# Conjecture study: do 26-connected rays suffice on surfaces of discrete topology?\n\n";
  if (!cfg.description.empty()) s += cfg.description + "\n\n";
  char line[512];
  std::snprintf(line, sizeof line,
                "%zu shapes of %zu planned, %zu (shape, view) cases, %zu front-facing points "
                "tested; criterion `%s`, normals `%s`, border6; %.1f s of shape work (sum over "
                "shapes; see meta.json for the machine). Made by `vox conjecture %s` from "
                "`shapes.csv` and `cases.csv`; the class rules are in docs/conjecture.md.\n\n",
                shapes.rows.size(), planned, total_cases, total_points,
                cfg.criterion.name().c_str(), cfg.normals.name().c_str(), seconds,
                cfg.source.c_str());
  s += line;
  s += "## Class rules (first match wins; all from `check_object` on the voxel set)\n\n";
  s += "| class | rule | conjecture claimed |\n|---|---|---|\n";
  s += "| thin | `tunnels26` > 0 (a 26-step crosses O, Fig. 2(a)) | no |\n";
  s += "| dt-wc | dt(6,26) or dt(26,6), and `well_composed(O)`, `well_composed(I)` report no "
       "critical configuration | **yes** |\n";
  s += "| dt(6,26) | `o6_connected`, `separating(26)`, every point passes `mr(6,26)` | **yes** |\n";
  s += "| dt(26,6) | `o6_connected`, `separating(6)`, every point passes `mr(26,6)` | **yes** |\n";
  s += "| closed | `o6_connected` and `separating(6)` or `separating(26)`; some point fails the "
       "MR test | no |\n";
  s += "| open | the rest | no |\n\n";
  s += "## Disagreements of 26- against 6-rays, per class\n\n";
  s += "`leak_inside`: 26 visible where 6 meets an inside point (a leak through the object); "
       "`leak_surface`: 26 visible where 6 is occluded by a surface point; `blocked26`: 26 "
       "occluded where 6 is visible. Points tested = front-facing points (both ray models use "
       "the same normals, so the same points).\n\n";
  s += "| class | claimed | shapes | resolutions | cases (ortho+persp) | points tested | "
       "leak_inside | leak_surface | blocked26 | cases with a disagreement | counterexamples |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> order = class_names();
  for (const auto& [c, a] : by)
    if (std::find(order.begin(), order.end(), c) == order.end()) order.push_back(c);
  for (const auto& c : order) {
    if (!by.count(c)) continue;
    const Agg& a = by.at(c);
    std::string res;
    for (int r : a.res) res += (res.empty() ? "" : ", ") + std::to_string(r);
    std::string links;
    const auto& w = wits[c];
    for (std::size_t i = 0; i < w.size() && i < 5; ++i)
      links += (links.empty() ? "" : ", ") + std::string("[") + w[i].second + "](witnesses/" +
               w[i].second + "/) (" + std::to_string(w[i].first) + " vox)";
    if (w.size() > 5) links += ", … (" + std::to_string(w.size()) + " in witnesses.csv)";
    if (links.empty()) links = "–";
    std::snprintf(line, sizeof line,
                  "| %s | %s | %zu | %s | %zu (%zu+%zu) | %zu | %zu | %zu | %zu | %zu (%s) | ",
                  c.c_str(), is_claimed(c) ? "yes" : "no", a.shapes, res.c_str(), a.cases, a.ortho,
                  a.persp, a.tested, a.leak_inside, a.leak_surface, a.blocked26,
                  a.disagreeing_cases, pct(a.disagreeing_cases, a.cases).c_str());
    s += line + links + " |\n";
  }
  s += "\n## Which is closer to the truth\n\n";
  s += "Errors = surface points whose discrete decision (visible or not) differs from the exact "
       "reference, summed over the cases; on the disagreeing points, how often each ray model "
       "agrees with the reference. Cube reference: the union of closed voxel cubes (every "
       "shape); mesh reference: the continuous solid (single primitives, slabs and meshes).\n\n";
  s += "| class | reference | cases | exactly visible | errors 6 | errors 26 | disagreements "
       "where 6 is right | where 26 is right |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : order) {
    if (!by.count(c)) continue;
    const Agg& a = by.at(c);
    std::snprintf(line, sizeof line, "| %s | cubes | %zu | %zu | %zu | %zu | %zu | %zu |\n",
                  c.c_str(), a.cube_cases, a.exc, a.e6c, a.e26c, a.r6c, a.r26c);
    s += line;
    if (a.mesh_cases) {
      std::snprintf(line, sizeof line, "| %s | mesh | %zu | %zu | %zu | %zu | %zu | %zu |\n",
                    c.c_str(), a.mesh_cases, a.exm, a.e6m, a.e26m, a.r6m, a.r26m);
      s += line;
    }
  }
  s += "\n## Shapes per family and class\n\n| family |";
  for (const auto& c : order)
    if (by.count(c)) s += " " + c + " |";
  s += "\n|---|";
  for (const auto& c : order)
    if (by.count(c)) s += "---|";
  s += "\n";
  for (const auto& f : families) {
    s += "| " + f + " |";
    for (const auto& c : order)
      if (by.count(c)) {
        const auto it = fam[f].find(c);
        s += " " + std::to_string(it == fam[f].end() ? 0 : it->second) + " |";
      }
    s += "\n";
  }
  s += "\n## What the evidence supports\n\n";
  for (const auto& c : order) {
    if (!by.count(c)) continue;
    const Agg& a = by.at(c);
    if (is_claimed(c)) {
      if (a.dis() == 0) {
        std::snprintf(line, sizeof line,
                      "- **%s**: no counterexample in %zu cases (%zu shapes, %zu points tested).\n",
                      c.c_str(), a.cases, a.shapes, a.tested);
        s += line;
      } else {
        std::snprintf(line, sizeof line,
                      "- **%s**: \"26-rays give the same visible set as 6-rays\" is refuted: "
                      "%zu disagreements in %zu of %zu cases (%zu shapes, %zu points tested): "
                      "%zu leaks through inside points, %zu past surface points, %zu blocked "
                      "only for 26. On the disagreeing points the cube reference sides with 26 "
                      "%zu times and with 6 %zu times.",
                      c.c_str(), a.dis(), a.disagreeing_cases, a.cases, a.shapes, a.tested,
                      a.leak_inside, a.leak_surface, a.blocked26, a.r26c, a.r6c);
        s += line;
        if (a.leak_inside == 0) {
          std::snprintf(line, sizeof line,
                        " No 26-ray leaks through an inside point in these %zu cases.", a.cases);
          s += line;
        }
        for (const auto& [kind, w] : smallest[c])
          s += " Smallest " + kind + " witness: [" + w.second + "](witnesses/" + w.second + "/) (" +
               std::to_string(w.first) + " voxels).";
        s += "\n";
      }
    } else {
      std::snprintf(line, sizeof line,
                    "- %s (not claimed): %zu disagreements in %zu of %zu cases (%zu through "
                    "inside points).\n",
                    c.c_str(), a.dis(), a.disagreeing_cases, a.cases, a.leak_inside);
      s += line;
    }
  }
  s += "\nEvery witness folder holds `scene.vol`, `witness.json` (camera in `vox visible` "
       "syntax, criterion, normals, the point, its class and checks), `ray.png`, and "
       "`rays6.ply` / `rays26.ply` exactly as `vox visible` writes them: re-check with the "
       "commands in `witness.json` (`recheck`), run inside the folder.\n";
  return s;
}

}  // namespace vox::conjecture
