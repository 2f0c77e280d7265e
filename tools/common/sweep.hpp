// Ensembles of runs (issue 6, docs/ARTICLE.md): a set of scenes, each run with several random
// realisations (fissure and strength seeds), run as `ikspes run` child processes on this machine
// or as a Slurm job array, then aggregated into per-case means with 95 % confidence intervals,
// Welch t-tests between the cases of each set, damage depth per clock direction, and the
// failures against the step.
//
// A sweep folder holds plan.json (what to run: cases, seeds, overrides; written once, checked on
// every later invocation), one run folder per case and realisation (CASE/seed-K/, a normal
// `ikspes run` folder plus run.log), and the aggregate: sweep.md, sweep.json, sweep.csv and PNGs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ikspes::sweep {

// ---- statistics -------------------------------------------------------------------------------

// Regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1].
double incomplete_beta(double a, double b, double x);
// Student t with df > 0 degrees of freedom: the CDF, and its quantile for p in (0, 1).
double student_t_cdf(double t, double df);
double student_t_quantile(double p, double df);

struct Summary {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation (n - 1); 0 for n < 2
  double min = 0.0, max = 0.0;
  double median = 0.0;  // the middle value (the mean of the two middle ones for even n)
  // Two-sided 95 % Student t interval mean +- t(0.975, n-1) sd / sqrt(n); only for n >= 2.
  bool has_ci = false;
  double ci_low = 0.0, ci_high = 0.0, half_width = 0.0;
};
Summary summarise(const std::vector<double>& values, double confidence = 0.95);

// Welch's unequal-variance t-test of equal means (two-sided). Needs n >= 2 in both samples.
// With no spread in either sample the test is degenerate: p = 1 if the means are equal, else 0
// (`degenerate` says so).
struct Welch {
  double t = 0.0, df = 0.0, p = 1.0;
  bool degenerate = false;
};
Welch welch_test(const std::vector<double>& a, const std::vector<double>& b);

// Paired t-test of equal means (two-sided) on the differences a[k] - b[k] of matched
// realisations (realisation k has the same seeds in every case, so much of the spread between
// realisations cancels). Needs n >= 2 pairs of equal-length samples. No spread of the
// differences: degenerate, p = 1 if they are all 0, else 0.
Welch paired_t_test(const std::vector<double>& a, const std::vector<double>& b);

// Wilcoxon–Mann–Whitney rank-sum test of a against b (two-sided), ties given mid-ranks. Robust
// where a few realisations are far from the rest (a failure cascade), where the t-test is not.
// p: the exact permutation distribution of a's rank sum (given the ties) when
// na + nb <= max_exact, else the normal approximation with the tie correction (`exact` false).
// u = a's rank sum - na (na + 1) / 2. All values equal: p = 1. Needs n >= 1 in both samples.
struct RankSum {
  double u = 0.0, p = 1.0;
  bool exact = true;
};
RankSum rank_sum_test(const std::vector<double>& a, const std::vector<double>& b,
                      std::size_t max_exact = 100);

// Holm–Bonferroni adjusted p-values (same order as the input), each capped at 1.
std::vector<double> holm_adjust(const std::vector<double>& p);

// ---- seeds ------------------------------------------------------------------------------------

// Realisation k (1, 2, ...) of every case uses the same two seeds, derived from k by splitmix64
// (so seeds are far apart in the generators' streams; consecutive small seeds of a
// multiplicative LCG give correlated sequences). The fissure seed lies in [1, lcg_m - 1].
struct Seeds {
  std::uint64_t fissures = 1, heterogeneity = 2;
};
Seeds realisation_seeds(int k, std::uint64_t lcg_m = 2147483647ULL);

// ---- the plan ---------------------------------------------------------------------------------

struct Case {
  std::string name;             // file stem, unique in the sweep: the run folder's name
  std::string set;              // the set it belongs to (compared within)
  std::filesystem::path scene;  // absolute path of the scene file
  std::string description;
  std::string shares_runs_with;  // another case with the identical scene (its runs are used)
};

struct Set {
  std::string name, varies;
  std::vector<std::string> cases;
};

struct Run {
  std::size_t case_index = 0;
  int seed = 1;  // realisation k
  Seeds seeds;
  std::string dir;  // relative to the sweep folder: CASE/seed-K
};

struct Plan {
  std::string description;
  int seeds = 0;
  std::vector<std::string> overrides;  // --set KEY=VALUE for every run
  std::vector<Case> cases;
  std::vector<Set> sets;
  std::vector<Run> runs;  // the runs to do (shared cases have none of their own)
  // The arguments a run's `ikspes run` gets after the scene: --set ... for the overrides and seeds.
  std::vector<std::string> run_arguments(const Run& run) const;
};

// Builds the plan from scene files and sweep files (*.sweep.json, docs/ARTICLE.md): every scene
// is loaded with the overrides and each realisation's seeds and validated before anything runs.
// Scene files given directly form one set, "all". Throws InputError naming the file at fault.
Plan make_plan(const std::vector<std::filesystem::path>& inputs, int seeds,
               const std::vector<std::string>& overrides);

// plan.json in the sweep folder: written on the first invocation; a later one with a different
// plan is refused (InputError), one without inputs reads it (resume, Slurm tasks, aggregation).
void write_plan(const std::filesystem::path& sweep_dir, const Plan& plan);
Plan read_plan(const std::filesystem::path& sweep_dir);
std::string plan_json(const Plan& plan);

// ---- running ----------------------------------------------------------------------------------

// A run is finished when its folder holds summary.json and report.json and its scene.json is
// the scene the plan asks for (a folder run for another scene is an InputError, never reused).
bool run_finished(const std::filesystem::path& sweep_dir, const Plan& plan, const Run& run);

struct RunOutcome {
  std::size_t index = 0;
  bool skipped = false;  // finished before (resume)
  bool ok = false;
  int exit_code = 0;
  double seconds = 0.0;
};

// The `ikspes` driver: $IKSPES_BIN if set, else `ikspes` beside this executable.
std::filesystem::path find_driver();

// Runs one run (index into plan.runs) unless finished: `ikspes run` with OMP_NUM_THREADS=1
// (or `threads`), output to DIR/run.log. An unfinished folder left by a killed run is removed
// first.
RunOutcome run_one(const std::filesystem::path& sweep_dir, const Plan& plan, std::size_t index,
                   const std::filesystem::path& driver, int threads = 1, bool verbose = true);

// Runs every unfinished run, at most `jobs` child processes at once.
std::vector<RunOutcome> run_local(const std::filesystem::path& sweep_dir, const Plan& plan,
                                  int jobs, const std::filesystem::path& driver, int threads = 1,
                                  bool verbose = true);

// Cores this process may use (sched_getaffinity), at least 1.
int available_cores();

// ---- aggregation ------------------------------------------------------------------------------

struct AggregateOptions {
  bool plots = true;         // PNGs through tools/common/sweep_plots.py (matplotlib)
  bool screenshots = false;  // ParaView screenshot of each case's first realisation
  double alpha = 0.05;       // significance level of the (Holm-adjusted) Welch tests
};

// Reads every run's report.json and writes sweep.md, sweep.json, sweep.csv (and the PNGs) into
// the sweep folder. Runs that are not finished are listed as missing; throws InputError if a
// case has no finished run at all. Returns the files written.
std::vector<std::filesystem::path> aggregate(const std::filesystem::path& sweep_dir,
                                             const Plan& plan, const AggregateOptions& options);

// ---- Slurm ------------------------------------------------------------------------------------

struct SlurmOptions {
  std::filesystem::path self;  // this executable (absolute)
  std::filesystem::path driver;
  std::vector<std::string> sbatch_args;  // extra sbatch options (--partition=..., --time=...)
  bool wait = false;                     // block until the aggregation job ends (sbatch --wait)
  bool plots = true;
  int max_parallel = 0;  // array throttle %N; 0 = no limit
};
struct SlurmJobs {
  std::string array_job, aggregate_job;
  std::filesystem::path array_script, aggregate_script;
};
// Writes SWEEP_DIR/slurm/{array.sh,aggregate.sh} and submits them: the array (one task per
// unfinished run) and the aggregation with --dependency=afterok on it. With nothing left to run
// only the aggregation is submitted. Throws InputError if sbatch fails.
SlurmJobs submit_slurm(const std::filesystem::path& sweep_dir, const Plan& plan,
                       const SlurmOptions& options);

}  // namespace ikspes::sweep
