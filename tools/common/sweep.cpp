#include "sweep.hpp"

#include <fcntl.h>
#include <sched.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ikspes/atomic_file.hpp"
#include "ikspes/error.hpp"
#include "ikspes/scene.hpp"
#include "pipeline.hpp"
#include "pvstate.hpp"
#include "python.hpp"

extern char** environ;

namespace ikspes::sweep {

namespace fs = std::filesystem;
using json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Statistics

namespace {

// Continued fraction of the incomplete beta function (modified Lentz).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300;
  constexpr double eps = 1e-15;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < eps) break;
  }
  return h;
}

}  // namespace

double incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0)) throw std::invalid_argument("incomplete_beta: a, b must be > 0");
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double ln_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(ln_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double student_t_cdf(double t, double df) {
  if (!(df > 0.0)) throw std::invalid_argument("student_t_cdf: df must be > 0");
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double tail = 0.5 * incomplete_beta(0.5 * df, 0.5, df / (df + t * t));
  return t > 0.0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double df) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("student_t_quantile: p must be in (0, 1)");
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -student_t_quantile(1.0 - p, df);
  double lo = 0.0, hi = 1.0;
  while (student_t_cdf(hi, df) < p) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e12) return hi;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-13 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Summary summarise(const std::vector<double>& v, double confidence) {
  Summary s;
  s.n = v.size();
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  {
    std::vector<double> w = v;
    std::sort(w.begin(), w.end());
    const std::size_t h = w.size() / 2;
    s.median = w.size() % 2 == 1 ? w[h] : 0.5 * (w[h - 1] + w[h]);
  }
  if (v.size() < 2) return s;
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / double(v.size() - 1));
  const double t = student_t_quantile(0.5 + 0.5 * confidence, double(v.size() - 1));
  s.has_ci = true;
  s.half_width = t * s.sd / std::sqrt(double(v.size()));
  s.ci_low = s.mean - s.half_width;
  s.ci_high = s.mean + s.half_width;
  return s;
}

Welch welch_test(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2)
    throw std::invalid_argument("welch_test: needs at least two values in each sample");
  const Summary sa = summarise(a), sb = summarise(b);
  const double va = sa.sd * sa.sd / double(a.size()), vb = sb.sd * sb.sd / double(b.size());
  Welch w;
  if (va + vb == 0.0) {
    w.degenerate = true;
    w.p = sa.mean == sb.mean ? 1.0 : 0.0;
    w.t = sa.mean == sb.mean ? 0.0 : std::copysign(INFINITY, sa.mean - sb.mean);
    w.df = double(a.size() + b.size() - 2);
    return w;
  }
  w.t = (sa.mean - sb.mean) / std::sqrt(va + vb);
  w.df = (va + vb) * (va + vb) / (va * va / double(a.size() - 1) + vb * vb / double(b.size() - 1));
  w.p = incomplete_beta(0.5 * w.df, 0.5, w.df / (w.df + w.t * w.t));
  return w;
}

Welch paired_t_test(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2)
    throw std::invalid_argument("paired_t_test: needs two samples of the same size >= 2");
  std::vector<double> d(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) d[k] = a[k] - b[k];
  const Summary s = summarise(d);
  Welch w;
  w.df = double(d.size() - 1);
  if (s.sd == 0.0) {
    w.degenerate = true;
    w.p = s.mean == 0.0 ? 1.0 : 0.0;
    w.t = s.mean == 0.0 ? 0.0 : std::copysign(INFINITY, s.mean);
    return w;
  }
  w.t = s.mean / (s.sd / std::sqrt(double(d.size())));
  w.p = incomplete_beta(0.5 * w.df, 0.5, w.df / (w.df + w.t * w.t));
  return w;
}

RankSum rank_sum_test(const std::vector<double>& a, const std::vector<double>& b,
                      std::size_t max_exact) {
  if (a.empty() || b.empty())
    throw std::invalid_argument("rank_sum_test: needs at least one value in each sample");
  const std::size_t na = a.size(), n = a.size() + b.size();
  std::vector<std::pair<double, bool>> pooled;  // value, from a
  for (double x : a) pooled.push_back({x, true});
  for (double x : b) pooled.push_back({x, false});
  std::stable_sort(pooled.begin(), pooled.end(),
                   [](const auto& l, const auto& r) { return l.first < r.first; });
  // Doubled mid-ranks are integers: first + last (1-based) of each run of ties.
  std::vector<long> rank2(n);
  long w2 = 0;      // a's doubled rank sum
  double ties = 0;  // sum of t^3 - t over the runs of ties
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && pooled[j + 1].first == pooled[i].first) ++j;
    const double t = double(j - i + 1);
    ties += t * t * t - t;
    for (std::size_t k = i; k <= j; ++k) {
      rank2[k] = long(i + 1 + j + 1);
      if (pooled[k].second) w2 += rank2[k];
    }
    i = j + 1;
  }
  RankSum r;
  r.u = 0.5 * double(w2) - 0.5 * double(na * (na + 1));
  const long e2 = long(na * (n + 1));  // the expected rank sum na (n + 1) / 2, doubled
  const long dev = std::labs(w2 - e2);
  if (ties == double(n) * double(n) * double(n) - double(n)) return r;  // all equal: p = 1
  if (n <= max_exact) {
    // count[k][s]: subsets of k of the pooled values whose doubled ranks sum to s.
    const long smax = long(n * (n + 1));
    std::vector<std::vector<double>> count(na + 1, std::vector<double>(std::size_t(smax) + 1, 0.0));
    count[0][0] = 1.0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = std::min(na, i + 1); k >= 1; --k)
        for (long s2 = smax; s2 >= rank2[i]; --s2)
          count[k][std::size_t(s2)] += count[k - 1][std::size_t(s2 - rank2[i])];
    double extreme = 0.0, all = 0.0;
    for (long s2 = 0; s2 <= smax; ++s2) {
      const double c = count[na][std::size_t(s2)];
      all += c;
      if (std::labs(s2 - e2) >= dev) extreme += c;
    }
    r.p = std::min(1.0, extreme / all);
    return r;
  }
  r.exact = false;
  const double nad = double(na), nb = double(n - na), nd = double(n);
  const double var = nad * nb / 12.0 * ((nd + 1.0) - ties / (nd * (nd - 1.0)));
  const double z = std::max(0.0, 0.5 * double(dev) - 0.5) / std::sqrt(var);  // continuity corr.
  r.p = std::min(1.0, std::erfc(z / std::sqrt(2.0)));
  return r;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](auto i, auto j) { return p[i] < p[j]; });
  std::vector<double> adj(m);
  double running = 0.0;
  for (std::size_t r = 0; r < m; ++r) {
    running = std::max(running, std::min(1.0, double(m - r) * p[order[r]]));
    adj[order[r]] = running;
  }
  return adj;
}

// ---------------------------------------------------------------------------------------------
// Seeds

namespace {
std::uint64_t splitmix64(std::uint64_t x) {
  std::uint64_t z = x + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

Seeds realisation_seeds(int k, std::uint64_t lcg_m) {
  Seeds s;
  const std::uint64_t range = lcg_m > 2 ? lcg_m - 1 : 1;
  s.fissures = 1 + splitmix64(2ULL * std::uint64_t(k)) % range;
  s.heterogeneity = 1 + splitmix64(2ULL * std::uint64_t(k) + 1ULL) % 2147483647ULL;
  return s;
}

// ---------------------------------------------------------------------------------------------
// The plan

std::vector<std::string> Plan::run_arguments(const Run& run) const {
  std::vector<std::string> a;
  for (const auto& o : overrides) a.push_back("--set=" + o);
  a.push_back("--set=fissures.seed=" + std::to_string(run.seeds.fissures));
  a.push_back("--set=heterogeneity.seed=" + std::to_string(run.seeds.heterogeneity));
  return a;
}

namespace {

std::vector<std::string> scene_overrides(const Plan& plan, const Run& run) {
  std::vector<std::string> o = plan.overrides;
  o.push_back("fissures.seed=" + std::to_string(run.seeds.fissures));
  o.push_back("heterogeneity.seed=" + std::to_string(run.seeds.heterogeneity));
  return o;
}

// The scene of a run as `ikspes run` resolves it (its scene.json).
json run_scene_json(const Plan& plan, const Run& run) {
  const Scene s = load_scene(plan.cases[run.case_index].scene, scene_overrides(plan, run));
  return json::parse(s.resolved_json);
}

std::string case_name_of(const fs::path& p) {
  std::string stem = p.filename().string();
  if (stem.size() > 5 && stem.ends_with(".json")) stem.resize(stem.size() - 5);
  return stem;
}

bool is_sweep_file(const fs::path& p) {
  return p.filename().string().ends_with(".sweep.json");
}

struct Input {
  fs::path scene;  // absolute
  std::string set, varies;
};

// Reads a sweep file: {"description", "seeds", "set": ["K=V", ...], "sets": [{"name", "varies",
// "scenes": [...]}]}; keys starting with '_' are comments.
void read_sweep_file(const fs::path& file, std::vector<Input>& inputs, std::string& description,
                     std::optional<int>& seeds, std::vector<std::string>& overrides,
                     std::vector<Set>& sets) {
  const std::string src = file.string();
  json j;
  try {
    j = json::parse(read_text_file(file));
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const auto p = what.find("parse error");
    throw InputError(src + ": invalid JSON: " + (p == std::string::npos ? what : what.substr(p)));
  } catch (const InputError&) {
    throw InputError(src + ": cannot open sweep file");
  }
  if (!j.is_object()) throw InputError(src + ": expected a JSON object");
  for (const auto& [k, v] : j.items()) {
    if (k.starts_with("_")) continue;
    if (k != "description" && k != "seeds" && k != "set" && k != "sets")
      throw InputError(src + ": " + k +
                       ": unknown key (expected description, seeds, set, sets; see "
                       "docs/ARTICLE.md)");
  }
  if (j.contains("description")) {
    if (!j["description"].is_string()) throw InputError(src + ": description: expected a string");
    description = j["description"].get<std::string>();
  }
  if (j.contains("seeds")) {
    const json& s = j["seeds"];
    if (!s.is_number_integer() || s.get<long>() < 1 || s.get<long>() > 10000)
      throw InputError(src + ": seeds: expected an integer from 1 to 10000, got " + s.dump());
    seeds = s.get<int>();
  }
  if (j.contains("set")) {
    const json& s = j["set"];
    if (!s.is_array()) throw InputError(src + ": set: expected an array of \"KEY=VALUE\" strings");
    for (const auto& o : s) {
      if (!o.is_string() || o.get<std::string>().find('=') == std::string::npos)
        throw InputError(src + ": set: expected \"KEY=VALUE\", got " + o.dump());
      overrides.push_back(o.get<std::string>());
    }
  }
  if (!j.contains("sets") || !j["sets"].is_array() || j["sets"].empty())
    throw InputError(src + ": sets: expected a non-empty array of {name, varies, scenes}");
  const fs::path base = fs::absolute(file).parent_path();
  for (std::size_t i = 0; i < j["sets"].size(); ++i) {
    const json& s = j["sets"][i];
    const std::string key = "sets." + std::to_string(i);
    if (!s.is_object()) throw InputError(src + ": " + key + ": expected an object");
    for (const auto& [k, v] : s.items())
      if (!k.starts_with("_") && k != "name" && k != "varies" && k != "scenes")
        throw InputError(src + ": " + key + "." + k +
                         ": unknown key (expected name, varies, scenes)");
    if (!s.contains("name") || !s["name"].is_string() || s["name"].get<std::string>().empty())
      throw InputError(src + ": " + key + ".name: expected a non-empty string");
    Set set;
    set.name = s["name"].get<std::string>();
    for (const auto& other : sets)
      if (other.name == set.name)
        throw InputError(src + ": " + key + ".name: set \"" + set.name + "\" given twice");
    if (s.contains("varies")) {
      if (!s["varies"].is_string())
        throw InputError(src + ": " + key + ".varies: expected a string");
      set.varies = s["varies"].get<std::string>();
    }
    if (!s.contains("scenes") || !s["scenes"].is_array() || s["scenes"].empty())
      throw InputError(src + ": " + key + ".scenes: expected a non-empty array of scene files");
    for (const auto& f : s["scenes"]) {
      if (!f.is_string()) throw InputError(src + ": " + key + ".scenes: expected file names");
      fs::path p = f.get<std::string>();
      if (p.is_relative()) p = base / p;
      p = p.lexically_normal();
      if (!fs::is_regular_file(p))
        throw InputError(src + ": " + key + ".scenes: " + p.string() + ": no such scene file");
      inputs.push_back({p, set.name, set.varies});
    }
    sets.push_back(set);
  }
}

}  // namespace

Plan make_plan(const std::vector<fs::path>& in, int seeds,
               const std::vector<std::string>& cli_overrides) {
  Plan plan;
  std::vector<Input> inputs;
  std::optional<int> file_seeds;
  std::vector<std::string> file_overrides;
  bool loose = false;
  for (const auto& p : in) {
    if (is_sweep_file(p)) {
      read_sweep_file(p, inputs, plan.description, file_seeds, file_overrides, plan.sets);
    } else {
      if (!fs::is_regular_file(p)) throw InputError(p.string() + ": cannot open scene file");
      inputs.push_back({fs::absolute(p).lexically_normal(), "all", ""});
      loose = true;
    }
  }
  if (inputs.empty()) throw UsageError("no scenes given");
  if (loose) {
    Set all;
    all.name = "all";
    all.varies = "the scenes given on the command line";
    for (const auto& s : plan.sets)
      if (s.name == "all")
        throw InputError(
            "a sweep file defines a set \"all\", the name of the "
            "set of scenes given directly; rename it");
    plan.sets.push_back(all);
  }
  plan.seeds = seeds > 0 ? seeds : file_seeds.value_or(3);
  plan.overrides = file_overrides;
  plan.overrides.insert(plan.overrides.end(), cli_overrides.begin(), cli_overrides.end());

  // Cases: one per scene file; the same file in several sets is one case.
  std::map<std::string, std::size_t> by_name;
  for (const auto& input : inputs) {
    const std::string name = case_name_of(input.scene);
    Set& set = *std::find_if(plan.sets.begin(), plan.sets.end(),
                             [&](const Set& s) { return s.name == input.set; });
    if (auto it = by_name.find(name); it != by_name.end()) {
      if (plan.cases[it->second].scene != input.scene)
        throw InputError(
            input.scene.string() + ": case name \"" + name + "\" (the file name) is also that of " +
            plan.cases[it->second].scene.string() + "; case names must be unique in a sweep");
      if (std::find(set.cases.begin(), set.cases.end(), name) == set.cases.end())
        set.cases.push_back(name);
      continue;
    }
    if (name == "plots" || name == "slurm" || name == "screenshots")
      throw InputError(input.scene.string() + ": the case name \"" + name +
                       "\" is a folder the sweep uses; rename the scene file");
    Case c;
    c.name = name;
    c.set = input.set;
    c.scene = input.scene;
    by_name[name] = plan.cases.size();
    plan.cases.push_back(c);
    set.cases.push_back(name);
  }

  // Validate every case (with the overrides, then each realisation's seeds); identical scenes
  // (apart from the description) share their runs.
  std::vector<json> identity(plan.cases.size());
  for (std::size_t ci = 0; ci < plan.cases.size(); ++ci) {
    Case& c = plan.cases[ci];
    const Scene scene = load_scene(c.scene, plan.overrides);
    pipeline::build_geometry(scene);  // outlines and fissures fit the model
    json id = json::parse(scene.resolved_json);
    c.description = id.value("description", "");
    id.erase("description");
    identity[ci] = {{"dir", c.scene.parent_path().string()}, {"scene", id}};
    for (std::size_t k = 0; k < ci; ++k)
      if (plan.cases[k].shares_runs_with.empty() && identity[k] == identity[ci]) {
        c.shares_runs_with = plan.cases[k].name;
        break;
      }
    if (!c.shares_runs_with.empty()) continue;
    const json res = json::parse(scene.resolved_json);
    const std::uint64_t m = res["fissures"]["lcg"]["m"].get<std::uint64_t>();
    for (int k = 1; k <= plan.seeds; ++k) {
      Run r;
      r.case_index = ci;
      r.seed = k;
      r.seeds = realisation_seeds(k, m);
      r.dir = c.name + "/seed-" + std::to_string(k);
      (void)load_scene(c.scene, scene_overrides(plan, r));  // the seeds are valid for it
      plan.runs.push_back(r);
    }
  }
  return plan;
}

std::string plan_json(const Plan& plan) {
  json j;
  j["format"] = "ikspes-sweep-plan 1";
  j["description"] = plan.description;
  j["seeds"] = plan.seeds;
  j["overrides"] = plan.overrides;
  json cases = json::array();
  for (const auto& c : plan.cases)
    cases.push_back({{"name", c.name},
                     {"set", c.set},
                     {"scene", c.scene.string()},
                     {"description", c.description},
                     {"shares_runs_with", c.shares_runs_with}});
  j["cases"] = cases;
  json sets = json::array();
  for (const auto& s : plan.sets)
    sets.push_back({{"name", s.name}, {"varies", s.varies}, {"cases", s.cases}});
  j["sets"] = sets;
  json runs = json::array();
  for (const auto& r : plan.runs)
    runs.push_back({{"case", plan.cases[r.case_index].name},
                    {"seed", r.seed},
                    {"fissures_seed", r.seeds.fissures},
                    {"heterogeneity_seed", r.seeds.heterogeneity},
                    {"dir", r.dir}});
  j["runs"] = runs;
  return j.dump(2) + "\n";
}

namespace {

Plan plan_from_json(const json& j, const std::string& src) {
  try {
    if (j.value("format", "") != "ikspes-sweep-plan 1")
      throw InputError(src + ": not an ikspes-sweep plan (format)");
    Plan p;
    p.description = j.at("description").get<std::string>();
    p.seeds = j.at("seeds").get<int>();
    p.overrides = j.at("overrides").get<std::vector<std::string>>();
    std::map<std::string, std::size_t> index;
    for (const auto& c : j.at("cases")) {
      Case k;
      k.name = c.at("name").get<std::string>();
      k.set = c.at("set").get<std::string>();
      k.scene = c.at("scene").get<std::string>();
      k.description = c.at("description").get<std::string>();
      k.shares_runs_with = c.at("shares_runs_with").get<std::string>();
      index[k.name] = p.cases.size();
      p.cases.push_back(k);
    }
    for (const auto& s : j.at("sets"))
      p.sets.push_back({s.at("name").get<std::string>(), s.at("varies").get<std::string>(),
                        s.at("cases").get<std::vector<std::string>>()});
    for (const auto& r : j.at("runs")) {
      Run run;
      const auto it = index.find(r.at("case").get<std::string>());
      if (it == index.end()) throw InputError(src + ": runs: unknown case " + r.at("case").dump());
      run.case_index = it->second;
      run.seed = r.at("seed").get<int>();
      run.seeds.fissures = r.at("fissures_seed").get<std::uint64_t>();
      run.seeds.heterogeneity = r.at("heterogeneity_seed").get<std::uint64_t>();
      run.dir = r.at("dir").get<std::string>();
      p.runs.push_back(run);
    }
    return p;
  } catch (const json::exception& e) {
    throw InputError(src + ": malformed plan: " + e.what());
  }
}

}  // namespace

Plan read_plan(const fs::path& sweep_dir) {
  const fs::path f = sweep_dir / "plan.json";
  if (!fs::is_regular_file(f))
    throw InputError(f.string() +
                     ": no such file (not a sweep folder; give the scenes to start one)");
  json j;
  try {
    j = json::parse(read_text_file(f));
  } catch (const json::parse_error& e) {
    throw InputError(f.string() + ": invalid JSON: " + e.what());
  }
  return plan_from_json(j, f.string());
}

void write_plan(const fs::path& sweep_dir, const Plan& plan) {
  const fs::path f = sweep_dir / "plan.json";
  if (fs::exists(f)) {
    const Plan old = read_plan(sweep_dir);
    // The same sweep with more (or fewer) realisations is the same sweep: the seeds of
    // realisation k do not depend on the count, so finished runs stay valid.
    json a = json::parse(plan_json(old)), b = json::parse(plan_json(plan));
    for (json* x : {&a, &b}) {
      x->erase("seeds");
      x->erase("runs");
    }
    if (a != b) {
      std::string what;
      for (const char* key : {"description", "overrides", "cases", "sets"})
        if (a[key] != b[key]) what += std::string(what.empty() ? "" : ", ") + key;
      throw InputError(f.string() + ": this folder holds another sweep (its " + what +
                       " differ); use another output folder, or run without scenes to resume it");
    }
    if (old.seeds == plan.seeds) return;
  }
  fs::create_directories(sweep_dir);
  write_text_file(f, plan_json(plan));
}

// ---------------------------------------------------------------------------------------------
// Running

bool run_finished(const fs::path& sweep_dir, const Plan& plan, const Run& run) {
  const fs::path dir = sweep_dir / run.dir;
  if (!fs::is_regular_file(dir / "summary.json") || !fs::is_regular_file(dir / "report.json"))
    return false;
  json have;
  try {
    have = json::parse(read_text_file(dir / "scene.json"));
  } catch (const std::exception&) {
    return false;
  }
  if (have != run_scene_json(plan, run))
    throw InputError((dir / "scene.json").string() +
                     ": this run was made with another scene than the sweep's (the scene file "
                     "changed since?); remove " +
                     dir.string() + " to run it again");
  return true;
}

fs::path find_driver() {
  if (const char* e = std::getenv("IKSPES_BIN"); e != nullptr && *e != '\0') {
    if (!fs::is_regular_file(e)) throw InputError(std::string(e) + ": IKSPES_BIN names no file");
    return e;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::is_regular_file(exe.parent_path() / "ikspes")) return exe.parent_path() / "ikspes";
  throw InputError("the ikspes driver was not found beside " + exe.string() +
                   "; set IKSPES_BIN or pass --driver");
}

int available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? int(n) : 1;
}

namespace {

// Starts `ikspes run` for a run, output to its run.log; returns the pid.
pid_t spawn_run(const fs::path& sweep_dir, const Plan& plan, const Run& run, const fs::path& driver,
                int threads) {
  const fs::path dir = sweep_dir / run.dir;
  std::error_code ec;
  fs::remove_all(dir, ec);  // what a killed run left
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the run folder: " + ec.message());
  std::vector<std::string> args = {driver.string(), "run",
                                   plan.cases[run.case_index].scene.string(), "-o", dir.string()};
  for (auto& a : plan.run_arguments(run)) args.push_back(a);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e)
    if (std::strncmp(*e, "OMP_NUM_THREADS=", 16) != 0) env.emplace_back(*e);
  env.push_back("OMP_NUM_THREADS=" + std::to_string(threads));
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string log = (dir / "run.log").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::fflush(stdout);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw InputError(driver.string() + ": cannot start: " + std::strerror(rc));
  return pid;
}

// SIGINT / SIGTERM while runs are going: stop the children, leave their folders unfinished (a
// later invocation runs them again) and exit.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop = sig;
}

struct StopSignals {
  struct sigaction old_int {
  }, old_term{};
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: waitpid returns EINTR
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

int exit_code_of(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

std::string last_line(const fs::path& file) {
  std::ifstream f(file);
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  return last;
}

void report_outcome(const fs::path& sweep_dir, const Plan& plan, const RunOutcome& o,
                    std::size_t done, std::size_t total) {
  const Run& r = plan.runs[o.index];
  if (o.ok)
    std::printf("[%zu/%zu] %s: finished in %.1f s\n", done, total, r.dir.c_str(), o.seconds);
  else
    std::printf("[%zu/%zu] %s: FAILED (exit code %d) after %.1f s; %s: %s\n", done, total,
                r.dir.c_str(), o.exit_code, o.seconds, (sweep_dir / r.dir / "run.log").c_str(),
                last_line(sweep_dir / r.dir / "run.log").c_str());
  std::fflush(stdout);
}

}  // namespace

RunOutcome run_one(const fs::path& sweep_dir, const Plan& plan, std::size_t index,
                   const fs::path& driver, int threads, bool verbose) {
  if (index >= plan.runs.size())
    throw UsageError("task " + std::to_string(index) + " is out of range (the plan has " +
                     std::to_string(plan.runs.size()) + " runs)");
  RunOutcome o;
  o.index = index;
  if (run_finished(sweep_dir, plan, plan.runs[index])) {
    o.skipped = o.ok = true;
    if (verbose) std::printf("%s: finished before, not run again\n", plan.runs[index].dir.c_str());
    return o;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = spawn_run(sweep_dir, plan, plan.runs[index], driver, threads);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw InputError(std::string("waitpid: ") + std::strerror(errno));
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.exit_code = exit_code_of(status);
  o.ok = o.exit_code == 0 && run_finished(sweep_dir, plan, plan.runs[index]);
  if (verbose) report_outcome(sweep_dir, plan, o, 1, 1);
  return o;
}

std::vector<RunOutcome> run_local(const fs::path& sweep_dir, const Plan& plan, int jobs,
                                  const fs::path& driver, int threads, bool verbose) {
  std::vector<RunOutcome> out;
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    if (run_finished(sweep_dir, plan, plan.runs[i])) {
      RunOutcome o;
      o.index = i;
      o.skipped = o.ok = true;
      out.push_back(o);
    } else {
      todo.push_back(i);
    }
  }
  // Realisation-major: every case's realisation k before any case's k + 1, so a sweep broken
  // off part way has (nearly) the same number of realisations for every case.
  std::stable_sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) {
    return plan.runs[a].seed < plan.runs[b].seed;
  });
  if (verbose)
    std::printf("%zu runs: %zu finished before, %zu to run, %d at a time (%d thread%s each)\n",
                plan.runs.size(), plan.runs.size() - todo.size(), todo.size(), jobs, threads,
                threads == 1 ? "" : "s");
  struct Active {
    std::size_t index;
    std::chrono::steady_clock::time_point start;
  };
  std::map<pid_t, Active> active;
  std::size_t next = 0, done = 0;
  g_stop = 0;
  const StopSignals signals;
  auto stop_children = [&] {
    for (const auto& [pid, a] : active) ::kill(pid, SIGTERM);
    for (const auto& [pid, a] : active) {
      int st = 0;
      while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
      }
    }
    active.clear();
  };
  while (next < todo.size() || !active.empty()) {
    if (g_stop != 0) {
      const std::size_t stopped = active.size();
      stop_children();
      throw InputError(std::string("interrupted (signal ") + std::to_string(int(g_stop)) + "): " +
                       std::to_string(stopped) + " run(s) stopped; run again to resume the sweep");
    }
    while (g_stop == 0 && next < todo.size() && int(active.size()) < std::max(1, jobs)) {
      const std::size_t i = todo[next++];
      if (verbose) {
        std::printf("start %s\n", plan.runs[i].dir.c_str());
        std::fflush(stdout);
      }
      pid_t pid = 0;
      try {
        pid = spawn_run(sweep_dir, plan, plan.runs[i], driver, threads);
      } catch (...) {
        stop_children();  // no orphans writing into the sweep folder
        throw;
      }
      active[pid] = {i, std::chrono::steady_clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw InputError(std::string("waitpid: ") + std::strerror(errno));
    }
    const auto it = active.find(pid);
    if (it == active.end()) continue;
    RunOutcome o;
    o.index = it->second.index;
    o.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.start).count();
    o.exit_code = exit_code_of(status);
    o.ok = o.exit_code == 0 && run_finished(sweep_dir, plan, plan.runs[o.index]);
    active.erase(it);
    ++done;
    if (verbose) report_outcome(sweep_dir, plan, o, done, todo.size());
    out.push_back(o);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  return out;
}

// ---------------------------------------------------------------------------------------------
// Aggregation

namespace {

json summary_json(const Summary& s) {
  json j = {{"n", s.n},     {"mean", s.mean}, {"sd", s.sd},
            {"min", s.min}, {"max", s.max},   {"median", s.median}};
  if (s.has_ci) {
    j["ci95"] = {s.ci_low, s.ci_high};
    j["ci95_half_width"] = s.half_width;
  } else {
    j["ci95"] = nullptr;
    j["ci95_half_width"] = nullptr;
  }
  return j;
}

struct RunData {
  int seed = 0;
  Seeds seeds;
  double tensile = 0, shear = 0, total = 0, wall_connected = 0;
  // Failures when the excavation began (the balance stage's; 0 without an excavation stage),
  // and since: the excavation's own damage, apart from what the fissures broke before it.
  double before_tensile = 0, before_shear = 0;
  double since_tensile() const { return tensile - before_tensile; }
  double since_shear() const { return shear - before_shear; }
  double since_total() const { return total - before_tensile - before_shear; }
  // Failures in the last 10 % of the steps since the excavation (of all steps without one), and
  // whether the run settled: at most 2, or 1 % of its failures, came in that last tenth.
  double late_failures = 0;
  bool settled() const { return late_failures <= std::max(2.0, 0.01 * total); }
  std::vector<std::string> tunnel_names;
  std::vector<double> max_depth;                // per tunnel
  std::vector<std::array<double, 12>> sectors;  // per tunnel, index hour % 12
  std::vector<long> rel_step;                   // failures against step, since excavation
  std::vector<double> h_tensile, h_shear, h_total;
  double wall_time_s = 0.0;
  long particles = 0, steps = 0;
  json in_situ;  // the report's in_situ_stress (principal directions, Kirsch hoop peak hours)
};

double at_step(const std::vector<long>& steps, const std::vector<double>& v, long s);

RunData read_run(const fs::path& dir, const Run& run) {
  const fs::path f = dir / "report.json";
  RunData d;
  d.seed = run.seed;
  d.seeds = run.seeds;
  try {
    const json j = json::parse(read_text_file(f));
    d.tensile = j.at("failures").at("tensile").get<double>();
    d.shear = j.at("failures").at("shear").get<double>();
    d.total = j.at("failures").at("total").get<double>();
    d.wall_connected = j.at("damage").at("wall_connected").get<double>();
    for (const auto& t : j.at("tunnels")) {
      d.tunnel_names.push_back(t.at("name").get<std::string>());
      d.max_depth.push_back(t.at("max_depth_m").get<double>());
      std::array<double, 12> s{};
      for (const auto& sec : t.at("sectors"))
        s[sec.at("hour").get<int>() % 12] = sec.at("depth_m").get<double>();
      d.sectors.push_back(s);
    }
    long excavation = 0;
    for (const auto& st : j.at("run").at("stages"))
      if (st.at("kind").get<std::string>() == "excavate") {
        excavation = st.at("first_step").get<long>();
        d.before_tensile = st.at("tensile").get<double>();  // cumulative at the stage's end
        d.before_shear = st.at("shear").get<double>();
        break;
      }
    for (const auto& h : j.at("failures_vs_step")) {
      d.rel_step.push_back(h.at("step").get<long>() - excavation);
      d.h_tensile.push_back(h.at("tensile").get<double>());
      d.h_shear.push_back(h.at("shear").get<double>());
      d.h_total.push_back(h.at("total").get<double>());
    }
    if (!d.rel_step.empty()) {
      const long first = std::max(0L, d.rel_step.front()), last = d.rel_step.back();
      const long from = first + (last - first) * 9 / 10;
      d.late_failures = d.h_total.back() - at_step(d.rel_step, d.h_total, from);
    }
    d.in_situ = j.at("in_situ_stress");
    d.wall_time_s = j.at("run").at("wall_time_s").get<double>();
    d.particles = j.at("run").at("particles").get<long>();
    d.steps = j.at("run").at("steps").get<long>();
  } catch (const json::exception& e) {
    throw InputError(f.string() + ": unexpected content: " + e.what());
  }
  return d;
}

// Value of a cumulative history at relative step s: the last row at or before s.
double at_step(const std::vector<long>& steps, const std::vector<double>& v, long s) {
  const auto it = std::upper_bound(steps.begin(), steps.end(), s);
  if (it == steps.begin()) return v.empty() ? 0.0 : v.front();
  return v[std::size_t(it - steps.begin()) - 1];
}

json history_json(const std::vector<RunData>& runs) {
  // The common range of all realisations, on the first one's grid, at most ~400 points.
  long lo = std::numeric_limits<long>::min(), hi = std::numeric_limits<long>::max();
  for (const auto& r : runs) {
    if (r.rel_step.empty()) return json::object();
    lo = std::max(lo, r.rel_step.front());
    hi = std::min(hi, r.rel_step.back());
  }
  std::vector<long> grid;
  for (long s : runs.front().rel_step)
    if (s >= lo && s <= hi) grid.push_back(s);
  if (grid.empty() || grid.back() != hi) grid.push_back(hi);
  const std::size_t stride = std::max<std::size_t>(1, (grid.size() + 399) / 400);
  std::vector<long> g;
  for (std::size_t i = 0; i < grid.size(); i += stride) g.push_back(grid[i]);
  if (g.back() != grid.back()) g.push_back(grid.back());
  json j;
  j["step_since_excavation"] = g;
  auto series = [&](auto member) {
    json mean = json::array(), sd = json::array(), mn = json::array(), mx = json::array();
    for (long s : g) {
      std::vector<double> v;
      for (const auto& r : runs) v.push_back(at_step(r.rel_step, r.*member, s));
      const Summary m = summarise(v);
      mean.push_back(m.mean);
      sd.push_back(m.sd);
      mn.push_back(m.min);
      mx.push_back(m.max);
    }
    return json{{"mean", mean}, {"sd", sd}, {"min", mn}, {"max", mx}};
  };
  j["tensile"] = series(&RunData::h_tensile);
  j["shear"] = series(&RunData::h_shear);
  j["total"] = series(&RunData::h_total);
  return j;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string mean_ci(const json& s, const char* f = "%.1f") {
  std::string out = fmt(f, s["mean"].get<double>());
  if (!s["ci95"].is_null())
    out +=
        " [" + fmt(f, s["ci95"][0].get<double>()) + ", " + fmt(f, s["ci95"][1].get<double>()) + "]";
  return out;
}

const char* kHours[12] = {"12", "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "11"};

std::string to_markdown(const json& j, const std::vector<std::string>& plots,
                        const std::vector<std::string>& shots) {
  std::ostringstream m;
  m << "# Sweep"
    << (j["description"].get<std::string>().empty() ? ""
                                                    : ": " + j["description"].get<std::string>())
    << "\n\n";
  m << "Realisations per case: " << j["seeds"] << " (fissure and strength seeds per realisation in "
    << "`sweep.json`; realisation k uses the same seeds in every case).";
  if (!j["overrides"].empty()) {
    m << " Overrides for every run:";
    for (const auto& o : j["overrides"]) m << " `--set " << o.get<std::string>() << "`";
    m << ".";
  }
  m << "\n\nMeans with 95 % Student t confidence intervals, mean ± t(0.975, n−1)·s/√n. Differences "
       "between the cases of a set, three tests, each two-sided with p-values Holm–Bonferroni-"
       "adjusted over the pairs of the set for each quantity: Welch's unequal-variance t-test; the "
       "Wilcoxon–Mann–Whitney rank-sum test (exact, mid-ranks for ties; robust where a few "
       "realisations cascade far beyond the others); and the paired t-test on the differences "
       "between realisations with the same seeds (realisation k has the same fissure and strength "
       "seeds in every case, so what the realisations share cancels: the sharpest of the three "
       "when the cases differ by a shift). Significant when the adjusted p < "
    << j["alpha"] << ". Failures before the excavation are the balance stage's (around the "
    << "fissures, before the tunnel exists); since the excavation, the rest. Damage depth: the "
       "deepest damage connected to the tunnel wall, measured "
    << "from the outline, per 30° clock sector (12 o'clock up, 3 o'clock right; `docs/REPORT.md`). "
       "Failures against the step: steps counted from the start of the excavation.\n";
  const auto& cases = j["cases"];
  auto find_case = [&](const std::string& n) -> const json& {
    for (const auto& c : cases)
      if (c["name"] == n) return c;
    throw std::logic_error("case " + n);
  };
  for (const auto& set : j["sets"]) {
    const std::string sn = set["name"].get<std::string>();
    m << "\n## Set " << sn;
    if (!set["varies"].get<std::string>().empty()) m << ": " << set["varies"].get<std::string>();
    m << "\n\n| case | scene | n | tensile | shear | total | before excavation | since excavation "
         "| wall-connected | max depth (m) | deepest sector (mean) | settled |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& n : set["cases"]) {
      const json& c = find_case(n.get<std::string>());
      m << "| " << c["name"].get<std::string>() << " | " << c["description"].get<std::string>();
      if (!c["shares_runs_with"].get<std::string>().empty())
        m << " (same scene as " << c["shares_runs_with"].get<std::string>() << ": its runs)";
      m << " | " << c["n"] << " | " << mean_ci(c["failures"]["tensile"]) << " | "
        << mean_ci(c["failures"]["shear"]) << " | " << mean_ci(c["failures"]["total"]) << " | "
        << mean_ci(c["failures"]["before_excavation"]) << " | "
        << mean_ci(c["failures"]["since_excavation"]["total"]) << " | "
        << mean_ci(c["wall_connected"]) << " | ";
      if (!c["tunnels"].empty()) {
        m << mean_ci(c["tunnels"][0]["max_depth_m"], "%.2f") << " | ";
        int best = -1;
        double deepest = 0.0;
        for (int h = 0; h < 12; ++h) {
          const double d =
              c["tunnels"][0]["sectors"][std::size_t(h)]["depth_m"]["mean"].get<double>();
          if (d > deepest) {
            deepest = d;
            best = h;
          }
        }
        if (best >= 0)
          m << kHours[best] << " o'clock (" << fmt("%.2f", deepest) << " m)";
        else
          m << "none";
      } else {
        m << " | ";
      }
      m << " | " << c["settled"] << " / " << c["n"] << " |\n";
    }
    m << "\nPer realisation: tensile / shear failures (before → since the excavation), "
         "max depth; a run is settled when the last tenth of its steps since the excavation added "
         "at most 2 failures or 1 % of them\n\n| case | realisations |\n|---|---|\n";
    for (const auto& n : set["cases"]) {
      const json& c = find_case(n.get<std::string>());
      m << "| " << c["name"].get<std::string>() << " |";
      const char* sep = " ";
      for (const auto& r : c["realisations"]) {
        auto count = [&](const char* k) { return fmt("%.0f", r[k].get<double>()); };
        m << sep << r["seed"] << ": " << count("tensile") << " / " << count("shear") << " ("
          << count("before_excavation") << " → " << count("since_excavation") << ")";
        if (!r["max_depth_m"].empty())
          m << ", " << fmt("%.1f", r["max_depth_m"][0].get<double>()) << " m";
        if (!r["settled"].get<bool>())
          m << ", **still failing** (+" << count("late_failures") << " in the last tenth)";
        sep = "; ";
      }
      m << " |\n";
    }
    {
      const json& st = find_case(set["cases"][0].get<std::string>())["in_situ_stress"];
      m << "\nIn-situ stress: σ1 axis at " << fmt("%.1f", st["sigma1_deg"].get<double>())
        << "° from +x (clock sectors " << st["sigma1_hours"][0] << " and " << st["sigma1_hours"][1]
        << "); Kirsch's hoop stress peaks on the σ3 axis (sectors "
        << st["kirsch_hoop_peak_hours"][0] << " and " << st["kirsch_hoop_peak_hours"][1] << ").\n";
    }
    m << "\nDamage depth (m) per clock hour, first tunnel: mean ± sd over the realisations\n\n| "
         "case |";
    for (const char* h : kHours) m << " " << h << " |";
    m << "\n|---|";
    for (int h = 0; h < 12; ++h) m << "---|";
    m << "\n";
    for (const auto& n : set["cases"]) {
      const json& c = find_case(n.get<std::string>());
      m << "| " << c["name"].get<std::string>() << " |";
      if (c["tunnels"].empty()) {
        m << "\n";
        continue;
      }
      for (const auto& s : c["tunnels"][0]["sectors"])
        m << " " << fmt("%.2f", s["depth_m"]["mean"].get<double>()) << " ± "
          << fmt("%.2f", s["depth_m"]["sd"].get<double>()) << " |";
      m << "\n";
    }
    bool any = false;
    for (const auto& cmp : j["comparisons"]) {
      if (cmp["set"] != sn) continue;
      if (!any) {
        m << "\nDifferences (Welch t-test and rank-sum test, each Holm-adjusted within the set and "
             "quantity)\n\n"
             "| quantity | case a | case b | mean a − b | median a − b | t | df | p | p (Holm) | "
             "significant | p (rank) | p (rank, Holm) | significant (rank) | p (paired) | "
             "p (paired, Holm) | significant (paired) |\n"
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        any = true;
      }
      m << "| " << cmp["quantity"].get<std::string>() << " | " << cmp["a"].get<std::string>()
        << " | " << cmp["b"].get<std::string>() << " | "
        << fmt("%.3g", cmp["difference"].get<double>()) << " | "
        << fmt("%.3g", cmp["median_difference"].get<double>()) << " | "
        << (cmp["t"].is_null() ? std::string("∞") : fmt("%.3g", cmp["t"].get<double>())) << " | "
        << fmt("%.3g", cmp["df"].get<double>()) << " | " << fmt("%.3g", cmp["p"].get<double>())
        << " | " << fmt("%.3g", cmp["p_holm"].get<double>()) << " | "
        << (cmp["significant"].get<bool>() ? "**yes**" : "no")
        << (cmp["degenerate"].get<bool>() ? " (no spread)" : "") << " | "
        << fmt("%.3g", cmp["p_rank"].get<double>()) << " | "
        << fmt("%.3g", cmp["p_rank_holm"].get<double>()) << " | "
        << (cmp["significant_rank"].get<bool>() ? "**yes**" : "no") << " | ";
      if (cmp["pairs"].get<std::size_t>() >= 2)
        m << fmt("%.3g", cmp["p_paired"].get<double>()) << " | "
          << fmt("%.3g", cmp["p_paired_holm"].get<double>()) << " | "
          << (cmp["significant_paired"].get<bool>() ? "**yes**" : "no")
          << (cmp["paired_degenerate"].get<bool>() ? " (no spread)" : "") << " |\n";
      else
        m << "– | – | – |\n";
    }
    if (!any && set["cases"].size() > 1)
      m << "\nNo tests: they need at least two finished realisations per case.\n";
    for (const auto& p : plots)
      if (p.find("_" + sn + ".png") != std::string::npos) m << "\n![" << p << "](" << p << ")\n";
  }
  if (!shots.empty()) {
    m << "\n## Final fracture fields (ParaView, first realisation)\n";
    for (const auto& s : shots) m << "\n![" << s << "](" << s << ")\n";
  }
  m << "\n## Runs\n\n"
    << j["finished_runs"] << " of " << j["planned_runs"] << " runs finished; total run time "
    << fmt("%.0f", j["cost"]["run_seconds"].get<double>())
    << " s (sum over runs, as reported by the solver).\n";
  if (!j["missing"].empty()) {
    m << "\nMissing (not finished, left out of the statistics):";
    for (const auto& x : j["missing"]) m << " `" << x.get<std::string>() << "`";
    m << "\n";
  }
  return m.str();
}

std::string csv_num(const json& v) {
  if (v.is_null()) return "";
  return fmt("%.10g", v.get<double>());
}

}  // namespace

std::vector<fs::path> aggregate(const fs::path& sweep_dir, const Plan& plan,
                                const AggregateOptions& options) {
  // Read every finished run.
  std::map<std::string, std::vector<RunData>> data;  // by owner case
  std::map<std::string, std::vector<std::string>> missing_by_case;
  json missing = json::array();
  std::size_t finished = 0;
  double run_seconds = 0.0;
  json cost_runs = json::array();
  for (const auto& r : plan.runs) {
    const std::string& cn = plan.cases[r.case_index].name;
    if (!run_finished(sweep_dir, plan, r)) {
      missing.push_back(r.dir);
      continue;
    }
    data[cn].push_back(read_run(sweep_dir / r.dir, r));
    ++finished;
    run_seconds += data[cn].back().wall_time_s;
    cost_runs.push_back({{"run", r.dir},
                         {"wall_time_s", data[cn].back().wall_time_s},
                         {"particles", data[cn].back().particles},
                         {"steps", data[cn].back().steps}});
  }
  json cases = json::array();
  std::map<std::string, const std::vector<RunData>*> runs_of;
  for (const auto& c : plan.cases) {
    const std::string owner = c.shares_runs_with.empty() ? c.name : c.shares_runs_with;
    const auto it = data.find(owner);
    if (it == data.end() || it->second.empty())
      throw InputError((sweep_dir / owner).string() + ": case " + c.name +
                       " has no finished run to aggregate");
    const auto& runs = it->second;
    runs_of[c.name] = &runs;
    auto col = [&](auto f) {
      std::vector<double> v;
      for (const auto& r : runs) v.push_back(f(r));
      return v;
    };
    json cj;
    cj["name"] = c.name;
    cj["set"] = c.set;
    cj["description"] = c.description;
    cj["scene"] = c.scene.filename().string();
    cj["shares_runs_with"] = c.shares_runs_with;
    cj["n"] = runs.size();
    cj["failures"] = {
        {"tensile", summary_json(summarise(col([](auto& r) { return r.tensile; })))},
        {"shear", summary_json(summarise(col([](auto& r) { return r.shear; })))},
        {"total", summary_json(summarise(col([](auto& r) { return r.total; })))},
        {"before_excavation",
         summary_json(summarise(col([](auto& r) { return r.before_tensile + r.before_shear; })))},
        {"since_excavation",
         {{"tensile", summary_json(summarise(col([](auto& r) { return r.since_tensile(); })))},
          {"shear", summary_json(summarise(col([](auto& r) { return r.since_shear(); })))},
          {"total", summary_json(summarise(col([](auto& r) { return r.since_total(); })))}}}};
    {
      std::size_t settled = 0;
      for (const auto& r : runs) settled += r.settled();
      cj["settled"] = settled;
    }
    cj["wall_connected"] = summary_json(summarise(col([](auto& r) { return r.wall_connected; })));
    json tunnels = json::array();
    for (std::size_t t = 0; t < runs.front().tunnel_names.size(); ++t) {
      for (const auto& r : runs)
        if (r.tunnel_names.size() != runs.front().tunnel_names.size())
          throw InputError((sweep_dir / owner).string() + ": realisations differ in their tunnels");
      json sectors = json::array();
      for (int h = 0; h < 12; ++h) {
        const int hour = h == 0 ? 12 : h;
        sectors.push_back(
            {{"hour", hour},
             {"clock_deg", 30.0 * h},
             {"depth_m", summary_json(summarise(col([&](auto& r) { return r.sectors[t][h]; })))}});
      }
      tunnels.push_back(
          {{"name", runs.front().tunnel_names[t]},
           {"max_depth_m", summary_json(summarise(col([&](auto& r) { return r.max_depth[t]; })))},
           {"sectors", sectors}});
    }
    cj["tunnels"] = tunnels;
    cj["in_situ_stress"] = runs.front().in_situ;
    cj["failures_vs_step"] = history_json(runs);
    json per = json::array();
    for (const auto& r : runs) {
      json pr = {{"seed", r.seed},
                 {"fissures_seed", r.seeds.fissures},
                 {"heterogeneity_seed", r.seeds.heterogeneity},
                 {"tensile", r.tensile},
                 {"shear", r.shear},
                 {"total", r.total},
                 {"before_excavation", r.before_tensile + r.before_shear},
                 {"since_excavation", r.since_total()},
                 {"late_failures", r.late_failures},
                 {"settled", r.settled()},
                 {"wall_connected", r.wall_connected},
                 {"max_depth_m", r.max_depth},
                 {"particles", r.particles},
                 {"steps", r.steps}};
      per.push_back(pr);
    }
    cj["realisations"] = per;
    cases.push_back(cj);
  }

  // Pairwise tests within each set: Welch's t and the rank-sum test, each Holm-adjusted per set
  // and quantity.
  json comparisons = json::array();
  const std::vector<std::pair<std::string, std::function<double(const RunData&)>>> quantities = {
      {"tensile", [](const RunData& r) { return r.tensile; }},
      {"shear", [](const RunData& r) { return r.shear; }},
      {"total", [](const RunData& r) { return r.total; }},
      {"since_excavation", [](const RunData& r) { return r.since_total(); }},
      {"max_depth_m",
       [](const RunData& r) { return r.max_depth.empty() ? 0.0 : r.max_depth.front(); }}};
  for (const auto& set : plan.sets) {
    for (const auto& q : quantities) {
      auto values = [&](const std::string& cn) {
        std::vector<double> v;
        for (const auto& r : *runs_of[cn]) v.push_back(q.second(r));
        return v;
      };
      auto by_seed = [&](const std::string& cn) {
        std::map<int, double> v;
        for (const auto& r : *runs_of[cn]) v[r.seed] = q.second(r);
        return v;
      };
      json group = json::array();
      std::vector<double> ps, ps_rank, ps_paired;
      for (std::size_t i = 0; i < set.cases.size(); ++i)
        for (std::size_t k = i + 1; k < set.cases.size(); ++k) {
          const auto a = values(set.cases[i]), b = values(set.cases[k]);
          if (a.size() < 2 || b.size() < 2) continue;
          const Welch w = welch_test(a, b);
          const RankSum rs = rank_sum_test(a, b);
          const Summary sa = summarise(a), sb = summarise(b);
          // Paired on the realisations both cases have (the same seeds).
          std::vector<double> pa, pb;
          {
            const auto ma = by_seed(set.cases[i]), mb = by_seed(set.cases[k]);
            for (const auto& [seed, v] : ma)
              if (const auto it = mb.find(seed); it != mb.end())
                pa.push_back(v), pb.push_back(it->second);
          }
          const bool paired = pa.size() >= 2;
          const Welch pt = paired ? paired_t_test(pa, pb) : Welch{};
          group.push_back({{"set", set.name},
                           {"quantity", q.first},
                           {"a", set.cases[i]},
                           {"b", set.cases[k]},
                           {"difference", sa.mean - sb.mean},
                           {"median_difference", sa.median - sb.median},
                           {"t", std::isfinite(w.t) ? json(w.t) : json(nullptr)},
                           {"df", w.df},
                           {"p", w.p},
                           {"degenerate", w.degenerate},
                           {"u", rs.u},
                           {"p_rank", rs.p},
                           {"rank_exact", rs.exact},
                           {"pairs", pa.size()},
                           {"t_paired", std::isfinite(pt.t) ? json(pt.t) : json(nullptr)},
                           {"p_paired", pt.p},
                           {"paired_degenerate", pt.degenerate}});
          ps.push_back(w.p);
          ps_rank.push_back(rs.p);
          ps_paired.push_back(pt.p);
        }
      const auto adj = holm_adjust(ps);
      const auto adj_rank = holm_adjust(ps_rank);
      const auto adj_paired = holm_adjust(ps_paired);
      for (std::size_t i = 0; i < group.size(); ++i) {
        group[i]["p_holm"] = adj[i];
        group[i]["significant"] = adj[i] < options.alpha;
        group[i]["p_rank_holm"] = adj_rank[i];
        group[i]["significant_rank"] = adj_rank[i] < options.alpha;
        group[i]["p_paired_holm"] = adj_paired[i];
        group[i]["significant_paired"] =
            group[i]["pairs"].get<std::size_t>() >= 2 && adj_paired[i] < options.alpha;
        comparisons.push_back(group[i]);
      }
    }
  }

  json j;
  j["format"] = "ikspes-sweep 1";
  j["description"] = plan.description;
  j["seeds"] = plan.seeds;
  j["overrides"] = plan.overrides;
  j["alpha"] = options.alpha;
  j["tests"] =
      "Welch two-sided t-test, Wilcoxon-Mann-Whitney rank-sum test (exact permutation "
      "distribution with mid-ranks) and paired t-test over the realisations with the same seeds, "
      "between each pair of cases of a set, each Holm-Bonferroni adjusted over the pairs of the "
      "set for each quantity; CI: Student t, 95 %";
  json sets = json::array();
  for (const auto& s : plan.sets)
    sets.push_back({{"name", s.name}, {"varies", s.varies}, {"cases", s.cases}});
  j["sets"] = sets;
  j["cases"] = cases;
  j["comparisons"] = comparisons;
  j["planned_runs"] = plan.runs.size();
  j["finished_runs"] = finished;
  j["missing"] = missing;
  j["cost"] = {{"run_seconds", run_seconds}, {"runs", cost_runs}};

  std::vector<fs::path> written;
  fs::create_directories(sweep_dir);
  write_text_file(sweep_dir / "sweep.json", j.dump(2) + "\n");
  written.push_back(sweep_dir / "sweep.json");

  // sweep.csv: one row per case.
  {
    std::ostringstream c;
    c << "case,set,n";
    for (const char* q : {"tensile", "shear", "total", "before_excavation", "since_excavation",
                          "wall_connected", "max_depth_m"})
      c << "," << q << "_mean," << q << "_sd," << q << "_ci95_low," << q << "_ci95_high";
    for (const char* h : kHours) c << ",depth_" << h << "h_mean";
    for (const char* h : kHours) c << ",depth_" << h << "h_sd";
    c << "\n";
    for (const auto& cj : cases) {
      c << cj["name"].get<std::string>() << "," << cj["set"].get<std::string>() << "," << cj["n"];
      auto put = [&](const json& s) {
        c << "," << csv_num(s["mean"]) << "," << csv_num(s["sd"]) << ","
          << csv_num(s["ci95"].is_null() ? json() : s["ci95"][0]) << ","
          << csv_num(s["ci95"].is_null() ? json() : s["ci95"][1]);
      };
      put(cj["failures"]["tensile"]);
      put(cj["failures"]["shear"]);
      put(cj["failures"]["total"]);
      put(cj["failures"]["before_excavation"]);
      put(cj["failures"]["since_excavation"]["total"]);
      put(cj["wall_connected"]);
      if (cj["tunnels"].empty()) {
        c << ",,,,";
        for (int h = 0; h < 24; ++h) c << ",";
      } else {
        put(cj["tunnels"][0]["max_depth_m"]);
        for (const auto& s : cj["tunnels"][0]["sectors"]) c << "," << csv_num(s["depth_m"]["mean"]);
        for (const auto& s : cj["tunnels"][0]["sectors"]) c << "," << csv_num(s["depth_m"]["sd"]);
      }
      c << "\n";
    }
    write_text_file(sweep_dir / "sweep.csv", c.str());
    written.push_back(sweep_dir / "sweep.csv");
  }

  // Plots.
  std::vector<std::string> plots;
  if (options.plots) {
    const std::string py = python::interpreter();
    if (!python::have_matplotlib(py)) {
      std::printf(
          "note: no plots: %s cannot import matplotlib (apt-get install "
          "python3-matplotlib), or pass --no-plots\n",
          py.c_str());
    } else {
      const fs::path script = python::find_script("sweep_plots.py", "IKSPES_SWEEP_PLOTS");
      fs::create_directories(sweep_dir / "plots");
      const int rc = python::run({py, script.string(), (sweep_dir / "sweep.json").string(),
                                  (sweep_dir / "plots").string()},
                                 false);
      if (rc != 0)
        throw InputError(script.string() + ": plotting failed (exit code " + std::to_string(rc) +
                         "); pass --no-plots to aggregate without plots");
      for (const auto& set : plan.sets)
        for (const char* kind : {"failures", "counts", "rose"}) {
          const std::string name = std::string("plots/") + kind + "_" + set.name + ".png";
          if (fs::is_regular_file(sweep_dir / name)) {
            plots.push_back(name);
            written.push_back(sweep_dir / name);
          }
        }
    }
  }

  // ParaView screenshots of the final fracture field, first realisation of each case.
  std::vector<std::string> shots;
  if (options.screenshots) {
    fs::create_directories(sweep_dir / "screenshots");
    for (const auto& c : plan.cases) {
      if (!c.shares_runs_with.empty()) continue;
      const fs::path run = sweep_dir / c.name / "seed-1";
      if (!fs::is_regular_file(run / "report.json")) continue;
      pvstate::Options po;
      po.screenshots = true;
      const pvstate::Result pv = pvstate::write_paraview_states(run, po);
      if (!pv.missing.empty()) {
        std::printf("note: no screenshots: %s\n", pv.missing.c_str());
        break;
      }
      const std::string name = "screenshots/" + c.name + "_fracture.png";
      fs::copy_file(run / "screenshots" / "fracture.png", sweep_dir / name,
                    fs::copy_options::overwrite_existing);
      shots.push_back(name);
      written.push_back(sweep_dir / name);
    }
  }

  write_text_file(sweep_dir / "sweep.md", to_markdown(j, plots, shots));
  written.insert(written.begin(), sweep_dir / "sweep.md");
  return written;
}

// ---------------------------------------------------------------------------------------------
// Slurm

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Captured {
  int status = 0;
  std::string out;
};

Captured capture(const std::vector<std::string>& args) {
  std::string cmd;
  for (const auto& a : args) cmd += (cmd.empty() ? "" : " ") + shell_quote(a);
  cmd += " 2>&1";
  std::fflush(stdout);
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw InputError("cannot run " + args.front() + ": " + std::strerror(errno));
  Captured c;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) c.out += buf;
  const int st = ::pclose(p);
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : 1;
  return c;
}

std::string job_id_of(const std::string& parsable) {
  // sbatch --parsable prints "JOBID" or "JOBID;CLUSTER"; take the last line's digits.
  std::istringstream in(parsable);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  const std::string id = last.substr(0, last.find(';'));
  if (id.empty() ||
      !std::all_of(id.begin(), id.end(), [](unsigned char c) { return std::isdigit(c); }))
    return "";
  return id;
}

// "0-3,5,7-9" from sorted indices.
std::string ranges(const std::vector<std::size_t>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t k = i;
    while (k + 1 < v.size() && v[k + 1] == v[k] + 1) ++k;
    s += (s.empty() ? "" : ",") + std::to_string(v[i]) + (k > i ? "-" + std::to_string(v[k]) : "");
    i = k + 1;
  }
  return s;
}

}  // namespace

SlurmJobs submit_slurm(const fs::path& sweep_dir_in, const Plan& plan, const SlurmOptions& o) {
  const fs::path sweep_dir = fs::absolute(sweep_dir_in).lexically_normal();
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < plan.runs.size(); ++i)
    if (!run_finished(sweep_dir, plan, plan.runs[i])) todo.push_back(i);
  const fs::path dir = sweep_dir / "slurm";
  fs::create_directories(dir);
  SlurmJobs jobs;
  jobs.array_script = dir / "array.sh";
  jobs.aggregate_script = dir / "aggregate.sh";
  const std::string self = shell_quote(o.self.string()), out = shell_quote(sweep_dir.string()),
                    driver = shell_quote(o.driver.string());
  write_text_file(
      jobs.array_script,
      "#!/bin/bash\n"
      "# One task per run of the sweep (written by ikspes-sweep --slurm): task K is run K\n"
      "# of " +
          (sweep_dir / "plan.json").string() +
          ".\n"
          "#SBATCH --job-name=ikspes-sweep\n"
          "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
          "#SBATCH --output=" +
          (dir / "task-%A_%a.log").string() +
          "\n"
          "set -euo pipefail\n"
          "export OMP_NUM_THREADS=1\n"
          "exec " +
          self + " -o " + out + " --driver " + driver + " --task \"$SLURM_ARRAY_TASK_ID\"\n");
  write_text_file(
      jobs.aggregate_script,
      "#!/bin/bash\n"
      "# Aggregation of the sweep once every task succeeded (written by ikspes-sweep --slurm).\n"
      "#SBATCH --job-name=ikspes-sweep-aggregate\n"
      "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
      "#SBATCH --output=" +
          (dir / "aggregate-%j.log").string() +
          "\n"
          "set -euo pipefail\n"
          "exec " +
          self + " -o " + out + " --aggregate-only" + (o.plots ? "" : " --no-plots") + "\n");
  fs::permissions(jobs.array_script, fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add);
  fs::permissions(jobs.aggregate_script, fs::perms::owner_exec | fs::perms::group_exec,
                  fs::perm_options::add);

  const std::string sbatch = std::getenv("IKSPES_SBATCH") ? std::getenv("IKSPES_SBATCH") : "sbatch";
  std::vector<std::string> dep;
  if (!todo.empty()) {
    std::vector<std::string> a = {sbatch, "--parsable", "--chdir=" + sweep_dir.string()};
    a.insert(a.end(), o.sbatch_args.begin(), o.sbatch_args.end());
    a.push_back("--array=" + ranges(todo) +
                (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : ""));
    a.push_back(jobs.array_script.string());
    const Captured c = capture(a);
    jobs.array_job = job_id_of(c.out);
    if (c.status != 0 || jobs.array_job.empty())
      throw InputError(sbatch + " (array) failed (exit code " + std::to_string(c.status) +
                       "): " + c.out);
    dep.push_back("--dependency=afterok:" + jobs.array_job);
  }
  std::vector<std::string> a = {sbatch, "--parsable", "--chdir=" + sweep_dir.string()};
  a.insert(a.end(), o.sbatch_args.begin(), o.sbatch_args.end());
  a.insert(a.end(), dep.begin(), dep.end());
  if (o.wait) a.push_back("--wait");
  a.push_back(jobs.aggregate_script.string());
  const Captured c = capture(a);
  jobs.aggregate_job = job_id_of(c.out);
  if (jobs.aggregate_job.empty() || (c.status != 0 && !o.wait))
    throw InputError(sbatch + " (aggregation) failed (exit code " + std::to_string(c.status) +
                     "): " + c.out);
  if (c.status != 0)
    throw InputError("the aggregation job " + jobs.aggregate_job +
                     " did not succeed (sbatch --wait "
                     "exit code " +
                     std::to_string(c.status) + "); see " + dir.string() + "/aggregate-" +
                     jobs.aggregate_job + ".log and the task logs there");
  return jobs;
}

}  // namespace ikspes::sweep
