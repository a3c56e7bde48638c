// SPDX-License-Identifier: GPL-3.0-or-later
// `vox voxelize` and `vox check`.

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "common.hpp"
#include "conjecture/study.hpp"
#include "outputs.hpp"
#include "vox/io/points.hpp"
#include "vox/io/volume.hpp"

namespace vox::cli {

namespace {

void print_scene_summary(const LoadedScene& ls) {
  const GridSpec& g = ls.spec();
  std::printf("grid %d x %d x %d, voxel size %.6g, origin (%.6g, %.6g, %.6g)\n", g.dims[0],
              g.dims[1], g.dims[2], g.h, g.origin.x(), g.origin.y(), g.origin.z());
  if (!ls.report().inputs.empty()) std::printf("%s", ls.report().summary().c_str());
  std::printf("objects %zu, surface points %zu, inside points %zu (border%d)\n",
              ls.objects().size(), ls.points().size(), ls.inside_count(),
              static_cast<int>(ls.border()));
}

std::string coord_str(Coord c) {
  return "(" + std::to_string(c.i) + "," + std::to_string(c.j) + "," + std::to_string(c.k) + ")";
}

}  // namespace

Runner add_voxelize(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "voxelize",
      "Voxelize closed meshes into a labelled volume (.vol, .binvox, .nrrd, .vti, .raw)");
  auto args = std::make_shared<SceneArgs>();
  auto out = std::make_shared<std::string>();
  auto compress = std::make_shared<bool>(false);
  args->add_to(*sub, true);
  sub->add_option("-o,--output", *out,
                  "Output volume, format by extension: .vol (DGtal), .binvox, .nrrd, .vti, .raw "
                  "(+ .raw.json); object ids (docs/formats.md)")
      ->required();
  sub->add_flag("--compress", *compress,
                ".vol Version 3 (zlib), NRRD gzip encoding, .vti zlib blocks (refused for "
                ".binvox and .raw)");
  return [=]() {
    const VolumeFormat fmt = check_volume_output("-o", *out, "", *compress);
    Stopwatch sw;
    LoadedScene ls = load_scene(*args);
    print_scene_summary(ls);
    const auto notes = write_scene_volume(*out, ls, fmt, VolumeLabels::ObjectId, *compress);
    for (const auto& n : notes) std::printf("note: %s\n", n.c_str());
    std::printf("wrote %s (%s, %.2f s)\n", out->c_str(), to_string(fmt).c_str(), sw.seconds());
    print_stats(*args, ls);
    return 0;
  };
}

namespace {

/// The names check_object reports, in its order (from a one-voxel probe scene, so that
/// --require is checked against the library's own list before any work).
const std::vector<std::string>& check_names() {
  static const std::vector<std::string> names = [] {
    GridSpec g;
    g.dims = {3, 3, 3};
    Scene s;
    s.ids = IdGrid(g, 0);
    s.ids[g.linear({1, 1, 1})] = 1;
    s.recount();
    std::vector<std::string> out;
    for (const auto& c : check_object(classify(std::move(s)), 1, {.max_examples = 0}))
      out.push_back(c.name);
    return out;
  }();
  return names;
}

/// The conjecture study's claimed surface classes (docs/conjecture.md: paper, dt(26,6),
/// dt(6,26)) that one object's checks satisfy; nullopt when a check they need is missing.
/// The predicates are read as conjecture::object_topology reads them.
std::optional<std::vector<std::string>> object_classes(const std::vector<CheckResult>& checks) {
  auto find = [&](const std::string& name) -> const CheckResult* {
    for (const auto& c : checks)
      if (c.name == name) return &c;
    return nullptr;
  };
  for (const char* n :
       {"o6_connected", "s6_touches_inside", "s26_touches_inside", "separating(6)",
        "separating(26)", "separating_components(6)", "separating_components(26)", "mr(26,6)",
        "mr(6,26)", "well_composed(O)", "well_composed(I)", "tunnels26", "i_tunnels26"})
    if (!find(n)) return std::nullopt;
  conjecture::Topology t;
  t.objects = 1;
  t.o6_connected = find("o6_connected")->pass;
  t.s6_touches_inside = find("s6_touches_inside")->pass;
  t.s26_touches_inside = find("s26_touches_inside")->pass;
  t.separating6 = find("separating(6)")->pass;
  t.separating26 = find("separating(26)")->pass;
  t.sep_components6 = find("separating_components(6)")->pass;
  t.sep_components26 = find("separating_components(26)")->pass;
  t.mr26_6_failed = find("mr(26,6)")->failed;
  t.mr6_26_failed = find("mr(6,26)")->failed;
  t.critical_O = find("well_composed(O)")->failed;
  t.critical_I = find("well_composed(I)")->failed;
  t.tunnels26 = find("tunnels26")->failed;
  t.i_tunnels26 = find("i_tunnels26")->failed;
  t.surface = find("s6_touches_inside")->tested;
  std::vector<std::string> out;
  for (const auto& h : conjecture::hypotheses())
    if (h.claimed && h.holds(t)) out.push_back(h.name);
  return out;
}

/// Append `word` to `list` with `sep` between words (appends: GCC 12 warns falsely
/// (-Wrestrict) on "literal" + string).
void add_word(std::string& list, const std::string& word, const char* sep) {
  if (!list.empty()) list += sep;
  list += word;
}

/// "a,mr(6,26),b" -> {"a", "mr(6,26)", "b"}: commas inside parentheses belong to the name.
std::vector<std::string> split_check_list(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  for (char c : text) {
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (c == ',' && depth <= 0) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
      continue;
    }
    if (c != ' ') cur += c;
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

/// What the report found, for the summary line and --strict.
struct CheckTally {
  std::size_t objects = 0, checks = 0, passed = 0;
  std::size_t required = 0, required_passed = 0;
  std::vector<std::string> failed_required;  ///< "name (object N)" in report order
  bool have_class = true;
  std::vector<std::string> classes;  ///< claimed classes every object satisfies
  bool first = true;
};

/// Print the topology report of every object (as text, or as one JSON document to
/// `json_path`, "-" for stdout); returns the tally of the checks (`require`: the names --strict
/// needs, empty: all).
CheckTally print_topology(const LoadedScene& ls, bool text, const std::string& json_path,
                          int examples, const std::vector<std::string>& require) {
  CheckOptions opt;
  opt.max_examples = examples;
  nlohmann::ordered_json js;
  js["scene"] = ls.description();
  js["border"] = static_cast<int>(ls.border());
  js["dims"] = {ls.spec().dims[0], ls.spec().dims[1], ls.spec().dims[2]};
  js["objects"] = nlohmann::ordered_json::array();
  CheckTally tally;
  for (const auto& obj : ls.objects()) {
    const auto checks = ls.check(obj.id, opt);
    ++tally.objects;
    if (text)
      std::printf("object %d (%s): %zu voxels\n", int(obj.id), obj.name.c_str(), obj.voxels);
    nlohmann::ordered_json jo = {{"id", obj.id}, {"name", obj.name}, {"voxels", obj.voxels}};
    jo["checks"] = nlohmann::ordered_json::array();
    for (const auto& c : checks) {
      ++tally.checks;
      tally.passed += c.pass;
      if (require.empty() || std::find(require.begin(), require.end(), c.name) != require.end()) {
        ++tally.required;
        tally.required_passed += c.pass;
        if (!c.pass) {
          std::string f = c.name;
          f += " (object ";
          f += std::to_string(obj.id);
          f += ')';
          tally.failed_required.push_back(std::move(f));
        }
      }
      if (text) {
        std::string ex;
        for (const auto& e : c.examples) ex += " " + coord_str(e);
        std::string hist;
        for (const auto& [k, v] : c.histogram) hist += " " + k + "=" + std::to_string(v);
        std::printf("  %-20s %s  tested %zu  failed %zu  pass-fraction %.4f%s%s%s%s\n",
                    c.name.c_str(), c.pass ? "PASS" : "FAIL", c.tested, c.failed, c.fraction,
                    c.detail.empty() ? "" : ("  " + c.detail).c_str(),
                    hist.empty() ? "" : ("  [" + hist.substr(1) + "]").c_str(),
                    ex.empty() ? "" : "  e.g.", ex.c_str());
      }
      nlohmann::ordered_json jc = {{"name", c.name},         {"pass", c.pass},
                                   {"tested", c.tested},     {"failed", c.failed},
                                   {"fraction", c.fraction}, {"detail", c.detail}};
      jc["examples"] = nlohmann::ordered_json::array();
      for (const auto& e : c.examples) jc["examples"].push_back({e.i, e.j, e.k});
      jc["histogram"] = nlohmann::ordered_json::object();
      for (const auto& [k, v] : c.histogram) jc["histogram"][k] = v;
      jo["checks"].push_back(std::move(jc));
    }
    // Surface classes: those every object satisfies.
    const auto cls = object_classes(checks);
    if (!cls) {
      tally.have_class = false;
    } else if (tally.first) {
      tally.classes = *cls;
    } else {
      std::vector<std::string> keep;
      for (const auto& c : tally.classes)
        if (std::find(cls->begin(), cls->end(), c) != cls->end()) keep.push_back(c);
      tally.classes = std::move(keep);
    }
    tally.first = false;
    js["objects"].push_back(std::move(jo));
  }
  if (!json_path.empty())
    write_json_output(json_path,
                      js.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  return tally;
}

}  // namespace

Runner add_check(CLI::App& app) {
  auto* sub = app.add_subcommand("check", "Surface and topology report of a scene");
  auto args = std::make_shared<SceneArgs>();
  auto json = std::make_shared<std::string>();
  auto examples = std::make_shared<int>(5);
  auto strict = std::make_shared<bool>(false);
  auto require_text = std::make_shared<std::string>();
  args->add_to(*sub, false);
  sub->add_option("--json", *json,
                  "Also write the report as JSON to FILE (.json); '-': the JSON alone on stdout")
      ->type_name("FILE|-");
  sub->add_option("--examples", *examples, "Failing voxels listed per check")
      ->check(int_range(0, 1000));
  sub->add_flag("--strict", *strict,
                "Exit 1 when the surface is in none of the classes paper, dt(26,6), dt(6,26) "
                "(every object must meet one class's checks; no scene passes all 17 checks: "
                "the (26,6) and (6,26) ones exclude each other), or, with --require, when one "
                "of the required checks fails");
  sub->add_option("--require", *require_text,
                  "Exit 1 when one of these checks fails in some object (implies --strict; "
                  "names as printed, separated by commas outside parentheses, e.g. "
                  "o6_connected,mr(6,26))")
      ->type_name("CHECK,...");
  return [=]() {
    check_json_output("--json", *json);
    const auto require =
        std::make_shared<std::vector<std::string>>(split_check_list(*require_text));
    if (sub->get_option("--require")->count() > 0 && require->empty())
      throw UsageError("--require '" + *require_text +
                       "': names no check (names as printed, e.g. o6_connected,mr(6,26))");
    for (const auto& r : *require)
      if (std::find(check_names().begin(), check_names().end(), r) == check_names().end()) {
        std::string all;
        for (const auto& n : check_names()) add_word(all, n, ", ");
        throw UsageError("--require " + r + ": no such check (" + all + ")");
      }
    const bool text = *json != "-";   // with --json -, stdout holds the JSON alone
    if (!text) args->notes = stderr;  // and the notes go to stderr
    LoadedScene ls = load_scene(*args);
    if (text) print_scene_summary(ls);
    const CheckTally t = print_topology(ls, text, *json, *examples, *require);
    if (text) {
      std::string line = "summary: " + std::to_string(t.objects) +
                         (t.objects == 1 ? " object, " : " objects, ") + std::to_string(t.passed) +
                         " of " + std::to_string(t.checks) + " checks passed";
      if (!require->empty()) {
        line += " (required: ";
        line += std::to_string(t.required_passed) + " of " + std::to_string(t.required) + ")";
      }
      if (t.have_class && t.objects > 0) {
        std::string cls;
        for (const auto& c : t.classes) add_word(cls, c, ", ");
        line += "; surface class: ";
        line += cls.empty() ? "none of paper, dt(26,6), dt(6,26)" : cls;
      }
      std::printf("%s\n", line.c_str());
      if (!json->empty()) std::printf("wrote %s\n", json->c_str());
    }
    print_stats(*args, ls);  // on stderr under --json -
    if (*strict && require->empty() && t.have_class && t.objects > 0 && t.classes.empty())
      throw InvalidInput(ls.description() + ": " + std::to_string(t.checks - t.passed) + " of " +
                         std::to_string(t.checks) +
                         " checks failed and the surface is in none of the classes paper, "
                         "dt(26,6), dt(6,26) (--strict; --require names checks instead)");
    if (!require->empty() && !t.failed_required.empty()) {
      std::string which;
      for (const auto& f : t.failed_required) add_word(which, f, ", ");
      throw InvalidInput(ls.description() + ": " + std::to_string(t.failed_required.size()) +
                         " of " + std::to_string(t.required) +
                         " checks failed (--strict): " + which);
    }
    return 0;
  };
}

}  // namespace vox::cli
