// finst bench: the paper's Table I — render scenarios for a list of seeds
// in memory, run every method on every frame, print PMOTA and time per frame.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"
#include "config_json.hpp"
#include "series.hpp"
#include "text.hpp"

#include "finst/eval/pmota.hpp"
#include "finst/eval/seen_apart.hpp"
#include "finst/pcl/individuator.hpp"
#include "finst/io/error.hpp"
#include "finst/sim/scenario.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace finst::cli {
namespace {

// A comma-separated list of flag values; empty items are ignored.
std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  for (auto& item : split_commas(s))
    if (!item.empty()) out.push_back(std::move(item));
  return out;
}

// The two readings of a scenario's synthetic truth: the hand not scored
// (background, as the paper, which does not annotate it), and scored as an object.
constexpr int kReadings = 2;
constexpr int kHandNotScored = 0, kHandScored = 1;

struct Cell {
  Series pmota[kReadings];  // per scored frame, all seeds
  Series time_ms;           // per frame, all seeds
  std::size_t id_switches[kReadings] = {0, 0};
};

struct Options {
  std::string scenarios = "stacking,unstacking,occluding", seeds = "4,5,6", methods = "location,proposed,feature";
  std::string segmentations;  // empty: the config's
  std::string config, json;
  int frames = 300;
  std::string objects = "3";
  bool score_hand = false;  // accepted for old scripts: both readings are always printed
  bool ceiling = false;
};

// What the flags ask for, checked.
struct Plan {
  std::vector<sim::ScenarioKind> kinds;
  std::vector<std::uint64_t> seeds;
  std::vector<int> objects;  ///< objects on the table: one table block per count
  /// One column per method and front end: every method with the first
  /// segmentation, then with the next.
  struct Column {
    Method method;
    Segmentation segmentation;
  };
  std::vector<Column> columns;
  bool name_segmentation = false;  ///< more than one front end: the columns say which
  IndividuatorConfig base;
  int name_width() const { return name_segmentation ? 18 : 9; }
  std::string name(std::size_t c) const {
    std::string n = to_string(columns[c].method);
    if (name_segmentation) n += std::string("/") + to_string(columns[c].segmentation);
    return n;
  }
};

// The names of a comma-separated flag, each parsed; an error names the flag.
template <typename T>
std::vector<T> parsed_list(const std::string& text, T (*parse)(const std::string&), const char* flag) {
  std::vector<T> out;
  for (const auto& name : split_list(text)) {
    try {
      out.push_back(parse(name));
    } catch (const std::invalid_argument& e) {
      throw io::Error(std::string(flag) + ": " + e.what());
    }
  }
  return out;
}

Plan plan_of(const Options& o) {
  Plan p;
  p.kinds = parsed_list(o.scenarios, &sim::parse_scenario_kind, "--scenarios");
  for (const auto& s : split_list(o.seeds)) {
    try {
      std::size_t used = 0;
      const unsigned long long v = std::stoull(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      p.seeds.push_back(v);
    } catch (const std::exception&) {
      throw io::Error("--seeds: '" + s + "' is not a non-negative integer");
    }
  }
  for (const auto& s : split_list(o.objects)) {
    int v = 0;
    try {
      std::size_t used = 0;
      v = std::stoi(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
    } catch (const std::exception&) {
      throw io::Error("--objects: '" + s + "' is not an integer");
    }
    if (v < 2 || v > 8) throw io::Error("--objects: " + s + " is not in [2, 8]");
    if (std::find(p.objects.begin(), p.objects.end(), v) == p.objects.end()) p.objects.push_back(v);
  }
  const std::vector<Method> methods = parsed_list(o.methods, &parse_method, "--methods");
  if (p.kinds.empty() || p.seeds.empty() || methods.empty() || p.objects.empty())
    throw io::Error("--scenarios, --seeds, --methods and --objects must not be empty");
  if (!o.config.empty()) p.base = read_config_file(o.config);
  std::vector<Segmentation> segmentations = parsed_list(o.segmentations, &parse_segmentation, "--segmentation");
  if (segmentations.empty()) segmentations.push_back(p.base.front_end.segmentation);
  p.base.front_end.segmentation = segmentations.front();  // the ceiling's front end
  p.name_segmentation = segmentations.size() > 1;
  for (const auto s : segmentations)
    for (const auto m : methods) p.columns.push_back({m, s});
  return p;
}

// One scenario and seed rendered in memory, every method run on every frame
// (and the seen-apart ceiling scored, when asked); their scores and times
// appended to `cells` (per method) and `ceiling`. False, and nothing run,
// when the seed cannot place that many objects.
bool run_seed(const Options& o, const Plan& plan, sim::ScenarioKind kind, int objects, std::uint64_t seed, std::vector<Cell>& cells,
              Cell& ceiling) {
  sim::ScenarioConfig sc;
  sc.kind = kind;
  sc.seed = seed;
  sc.frames = o.frames;
  sc.objects = objects;
  if (objects < sim::min_objects(kind))
    throw io::Error("--objects: the " + std::string(sim::to_string(kind)) + " scenario needs at least " + std::to_string(sim::min_objects(kind)) +
                    " objects");
  std::unique_ptr<const sim::Scenario> made;
  try {
    made = std::make_unique<const sim::Scenario>(sc);
  } catch (const std::invalid_argument&) {
    return false;  // this seed's layout has no room for them
  }
  const sim::Scenario& scenario = *made;
  std::vector<std::unique_ptr<Individuator<pcl::PointXYZRGBL>>> runs;
  eval::PmotaOptions po[kReadings];
  po[kHandNotScored].ignore_labels.push_back(scenario.hand_label());
  std::vector<eval::PmotaAccumulator> scores[kReadings];
  for (const auto& column : plan.columns) {
    IndividuatorConfig c = plan.base;
    c.method = column.method;
    c.front_end.segmentation = column.segmentation;
    runs.push_back(std::make_unique<Individuator<pcl::PointXYZRGBL>>(c));
    for (int h = 0; h < kReadings; ++h) scores[h].emplace_back(po[h]);
  }
  LocationFrontEnd front_end(plan.base.front_end, plan.base.sensor);
  eval::SeenApart seen_apart[kReadings] = {eval::SeenApart(po[kHandNotScored].ignore_labels), eval::SeenApart(po[kHandScored].ignore_labels)};
  eval::PmotaAccumulator ceiling_score[kReadings] = {eval::PmotaAccumulator(po[kHandNotScored]), eval::PmotaAccumulator(po[kHandScored])};
  sim::Renderer renderer;
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  std::vector<std::uint32_t> truth;
  Progress progress(std::string("finst bench ") + sim::to_string(kind) + " seed " + std::to_string(seed));
  for (int k = 0; k < o.frames; ++k) {
    scenario.render_frame(k, renderer, cloud);
    truth.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) truth[i] = cloud[i].label;
    for (std::size_t m = 0; m < plan.columns.size(); ++m) {
      const auto t0 = std::chrono::steady_clock::now();
      const FrameResult r = runs[m]->process(cloud);
      const auto t1 = std::chrono::steady_clock::now();
      cells[m].time_ms.values.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      for (int h = 0; h < kReadings; ++h) scores[h][m].add_frame(truth, r.labels);
    }
    if (o.ceiling) {
      const std::vector<std::uint32_t> segments = front_end.process(cloud).labels;
      for (int h = 0; h < kReadings; ++h) ceiling_score[h].add_frame(truth, seen_apart[h].label(truth, segments));
    }
    progress.update(k + 1, o.frames);
  }
  progress.finish();
  for (int h = 0; h < kReadings; ++h) {
    for (std::size_t m = 0; m < plan.columns.size(); ++m) {
      const auto s = scores[h][m].summary();
      for (const auto& f : s.per_frame)
        if (!std::isnan(f.pmota)) cells[m].pmota[h].values.push_back(f.pmota);
      cells[m].id_switches[h] += s.totals.id_switches;
    }
    for (const auto& f : ceiling_score[h].summary().per_frame)
      if (!std::isnan(f.pmota)) ceiling.pmota[h].values.push_back(f.pmota);
  }
  return true;
}

// A scenario's rows: printed, and appended to `out`.
// (Columns: PMOTA and its std with the hand not scored, then scored.)
void print_rows(const Options& o, const Plan& plan, sim::ScenarioKind kind, int objects, const std::vector<std::uint64_t>& seeds,
                const std::vector<Cell>& cells, const Cell& ceiling, nlohmann::json& out) {
  // With several object counts the scenario cell names the count: "stacking/4".
  std::string scenario = sim::to_string(kind);
  if (plan.objects.size() > 1) scenario += "/" + std::to_string(objects);
  for (std::size_t m = 0; m < plan.columns.size(); ++m) {
    const Cell& c = cells[m];
    const Series &a = c.pmota[kHandNotScored], &b = c.pmota[kHandScored];
    std::printf("%-12s %-*s %8.4f %7.4f %8.4f %7.4f %9.2f %8.2f %8.2f %6zu %6zu\n", scenario.c_str(), plan.name_width(), plan.name(m).c_str(),
                a.mean(), a.stddev(), b.mean(), b.stddev(), c.time_ms.mean(), c.time_ms.stddev(), c.time_ms.quantile(0.99),
                c.id_switches[kHandNotScored], c.id_switches[kHandScored]);
    out.push_back({{"scenario", sim::to_string(kind)},
                   {"objects", objects},
                   {"seeds", seeds},
                   {"method", to_string(plan.columns[m].method)},
                   {"segmentation", to_string(plan.columns[m].segmentation)},
                   {"pmota_mean", a.mean()},
                   {"pmota_std", a.stddev()},
                   {"pmota_hand_mean", b.mean()},
                   {"pmota_hand_std", b.stddev()},
                   {"ms_mean", c.time_ms.mean()},
                   {"ms_std", c.time_ms.stddev()},
                   {"ms_p99", c.time_ms.quantile(0.99)},
                   {"id_switches", c.id_switches[kHandNotScored]},
                   {"id_switches_hand", c.id_switches[kHandScored]},
                   {"frames", c.time_ms.values.size()}});
  }
  if (o.ceiling) {
    const Series &a = ceiling.pmota[kHandNotScored], &b = ceiling.pmota[kHandScored];
    std::printf("%-12s %-*s %8.4f %7.4f %8.4f %7.4f %9s %8s %8s %6s %6s\n", scenario.c_str(), plan.name_width(), "ceiling", a.mean(), a.stddev(),
                b.mean(), b.stddev(), "-", "-", "-", "-", "-");
    out.push_back({{"scenario", sim::to_string(kind)},
                   {"objects", objects},
                   {"seeds", seeds},
                   {"method", "seen-apart ceiling"},
                   {"pmota_mean", a.mean()},
                   {"pmota_std", a.stddev()},
                   {"pmota_hand_mean", b.mean()},
                   {"pmota_hand_std", b.stddev()},
                   {"frames", a.values.size()}});
  }
  std::fflush(stdout);
}

}  // namespace

Runner add_bench(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("--scenarios", o->scenarios, "Comma-separated scenarios")->capture_default_str();
  app.add_option("--seeds", o->seeds, "Comma-separated seeds (1-3 tune the defaults; use others to test)")
      ->capture_default_str();
  app.add_option("--methods", o->methods, "Comma-separated methods: location, proposed, feature")
      ->capture_default_str();
  app.add_option("--segmentation", o->segmentations,
                 "Comma-separated front ends: euclidean, convex (default: the config file's, else convex); "
                 "each method runs with each")
      ->capture_default_str();
  app.add_option("--frames", o->frames, "Frames per sequence (>= 30)")->capture_default_str();
  app.add_option("--objects", o->objects,
                 "Comma-separated counts of objects on the table, 2-8 (scenario variations, one block of rows each; "
                 "unstacking needs >= 3 and skips smaller counts of a list)")
      ->capture_default_str();
  app.add_option("--config", o->config, "Parameters (JSON, as finst run --config); the method is set per column");
  app.add_option("--json", o->json, "Also write the table as JSON to this file");
  app.add_flag("--score-hand", o->score_hand, "Accepted for old scripts: both readings are always printed")->group("");
  app.add_flag(
      "--ceiling", o->ceiling,
      "Also score the seen-apart ceiling: an ideal method that learns each object the first time the front end "
      "sees it in a segment of its own (docs/results.md)");
  return [o]() -> int {
    const Plan plan = plan_of(*o);
    nlohmann::json out = nlohmann::json::array();
    std::string counts;
    for (const int n : plan.objects) counts += (counts.empty() ? "" : ",") + std::to_string(n);
    std::printf("%-12s %-*s %8s %7s %8s %7s %9s %8s %8s %6s %6s  (%zu seeds, %d frames, %s objects each; PMOTA, IDsw: hand not scored; "
                "+hand: scored as an object)\n",
                "scenario", plan.name_width(), "method", "PMOTA", "std", "+hand", "std", "ms/frame", "std", "p99", "IDsw", "+hand",
                plan.seeds.size(), o->frames, counts.c_str());
    for (const int objects : plan.objects)
      for (const auto kind : plan.kinds) {
        // In a list, a count the scenario cannot have is skipped; alone, it is an error (run_seed).
        if (plan.objects.size() > 1 && objects < sim::min_objects(kind)) {
          std::printf("%-12s (skipped: %s needs at least %d objects)\n", (std::string(sim::to_string(kind)) + "/" + std::to_string(objects)).c_str(),
                      sim::to_string(kind), sim::min_objects(kind));
          continue;
        }
        std::vector<Cell> cells(plan.columns.size());
        Cell ceiling;
        std::vector<std::uint64_t> ran;
        const std::string block = std::string(sim::to_string(kind)) + "/" + std::to_string(objects);
        for (const auto seed : plan.seeds) {
          if (run_seed(*o, plan, kind, objects, seed, cells, ceiling)) {
            ran.push_back(seed);
          } else {  // one seed without room is left out of its block, and said so
            std::printf("%-12s (seed %llu skipped: no room on its table for %d objects)\n", block.c_str(),
                        static_cast<unsigned long long>(seed), objects);
          }
        }
        if (ran.empty())
          throw io::Error("--objects: no seed of " + block + " can place " + std::to_string(objects) + " objects on the table; use other seeds or fewer objects");
        print_rows(*o, plan, kind, objects, ran, cells, ceiling, out);
      }
    if (!o->json.empty()) {
      std::ofstream f(o->json);
      f << nlohmann::json{{"seeds", plan.seeds},
                          {"frames", o->frames},
                          {"objects", plan.objects},
                          {"readings", "pmota_*, id_switches: the hand not scored; pmota_hand_*, id_switches_hand: scored as an object"},
                          {"rows", out}}
               .dump(2)
        << '\n';
      if (!f) throw io::Error(o->json + ": cannot write");
    }
    return 0;
  };
}

}  // namespace finst::cli
