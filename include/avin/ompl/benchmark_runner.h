#pragma once
// The cfg benchmark runner: cfg -> problems x planners -> ompl::tools::Benchmark -> .log per problem
// -> SQLite database (ompl_benchmark_statistics) -> PNG plots -> summary table.
//
//   avin::planning::PlannerRegistry registry = avin::planning::PlannerRegistry::withDefaults();
//   avin::planning::BenchmarkRunOptions options;
//   auto cfg = avin::planning::loadBenchmarkConfig("benchmarks/configs/default.cfg", registry, options);
//   auto report = avin::planning::runBenchmark(cfg, registry, options);
//   std::cout << avin::planning::formatSummary(report.summary);
//
// Outputs (docs/BENCHMARKING.md): with the cfg's log path <dir>/<stem>.log,
//   - one log per problem instance: <dir>/<stem>.log when the cfg holds a single instance, else
//     <dir>/<stem>_<instance>.log (an instance is a [problem] section, or one environment of a
//     generated set, named <name>_<index>);
//   - <dir>/<stem>.db (all logs), <dir>/<stem>_{time,length,success,expansions}.png;
//   - with save_paths: <dir>/<stem>_<instance>_<planner>_<run>.path (all) or
//     <dir>/<stem>_<instance>_<planner>.path (shortest / best: the shortest exact solution).
// Every file is written atomically.
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <ompl/geometric/SimpleSetup.h>

#include "avin/ompl/benchmark_config.h"
#include "avin/ompl/footprint_world.h"
#include "avin/ompl/grid2d_problem.h"
#include "avin/ompl/planner_registry.h"

namespace avin::planning
{
    /** How to run a cfg (the tool's command-line options). */
    struct BenchmarkRunOptions
    {
        /** Progress lines (one per run) and notes; nullptr = quiet. */
        std::ostream *out{nullptr};
        /** Plugin files loaded before the cfg's (e.g. avin_benchmark --plugin). */
        std::vector<std::string> plugins;
        /** Also load the files in AVIN_PLANNER_PLUGINS. */
        bool pluginsFromEnvironment{true};
        /** Overrides of the cfg's [benchmark] values (e.g. for a quick check). */
        std::optional<double> timeLimit;
        std::optional<unsigned> runCount;
        /** Log path override ("" = the cfg's output). */
        std::string output;
        /** Build the SQLite database with this program ("" = no database). */
        std::string statisticsProgram{"/usr/bin/ompl_benchmark_statistics"};
        /** Plot with this script (scripts/plot_benchmark.py; "" = no plots; needs the database). */
        std::string plotScript;
        std::string python{"/usr/bin/python3"};
    };

    /** One planning problem of a cfg, ready for ompl::tools::Benchmark. */
    struct BenchmarkProblem
    {
        std::string name;                          ///< experiment name (unique in the cfg; no spaces)
        const ProblemConfig *config{nullptr};      ///< the [problem] section it comes from
        int index{-1};                             ///< environment index of a generated set (-1: none)
        ompl::geometric::SimpleSetupPtr setup;     ///< start, goal (threshold), objective
        FootprintWorldPtr world;                   ///< SE(2) problems
        GridPtr grid;                              ///< 2D problems
        double start[3]{0, 0, 0}, goal[3]{0, 0, 0};  ///< metres, radians
    };

    /** The problems of one [problem] section: one, or one per environment of a generated set
     *  (its start and first task's goal). Checks that start and goal are valid.
     *  @throws avin::InputError naming the cfg and line. */
    std::vector<BenchmarkProblem> buildProblems(const ProblemConfig &problem, const std::string &source);

    /** Per problem x planner results. Medians are NaN when no run reports the value. */
    struct PlannerRunSummary
    {
        std::string problem;
        std::string planner;
        unsigned runs{0};
        double successPercent{0};   ///< exact solutions ("solved")
        double medianTime{0};       ///< all runs [s]
        double medianLength{0};     ///< exact solutions ("solution length") [m]
        double medianExpansions{0}; ///< runs that report "expansions"
        double validPercent{0};     ///< exact solutions that pass the independent re-check (NaN: none)
    };

    struct BenchmarkReport
    {
        std::vector<std::string> logs;
        std::string database;            ///< "" when not built
        std::vector<std::string> plots;
        std::vector<std::string> paths;  ///< save_paths files
        /** Per [problem] section x planner: a generated set's environments are pooled (its problem
         *  column reads "<name> (<count>)"). */
        std::vector<PlannerRunSummary> summary;
        /** Per problem instance (experiment) x planner. */
        std::vector<PlannerRunSummary> instanceSummary;
        std::vector<std::string> warnings;
    };

    /** Reads a cfg: first loads the plugins of @p options, of the cfg's [benchmark] plugins line and
     *  of AVIN_PLANNER_PLUGINS into @p registry, then parses the cfg with the registry's keys.
     *  @throws avin::InputError. */
    BenchmarkConfig loadBenchmarkConfig(const std::string &path, PlannerRegistry &registry,
                                        const BenchmarkRunOptions &options);

    /** The log file of each problem instance (see the header comment). */
    std::vector<std::string> logFileNames(const std::string &cfgLog, const std::vector<std::string> &instanceNames);

    /** Runs the benchmark of @p cfg. Input errors (problems, planners, parameters, problem.*) are
     *  all reported before the first run. @throws avin::InputError, avin::Error. */
    BenchmarkReport runBenchmark(const BenchmarkConfig &cfg, const PlannerRegistry &registry,
                                 const BenchmarkRunOptions &options);

    /** The summary table (problem x planner: success %, median time, path length, expansions, valid %). */
    std::string formatSummary(const std::vector<PlannerRunSummary> &summary);

    /** One SE(2) problem's lower bound on focal-search expansions (search/focal_bound.h), beside
     *  LatticeAStar's expansions with the same anchor heuristic (dijkstra2d_turn). */
    struct FocalBoundRow
    {
        std::string problem;       ///< the [problem] section's name
        int index{-1};             ///< environment of a generated set (-1: none)
        bool reachable{false};     ///< the lattice goal anchor is reachable
        std::size_t astarExpansions{0};
        std::size_t pathStates{0};  ///< on one optimal lattice path, both anchors included (information)
        std::size_t mustExpand{0};  ///< #{n : g*(n) + h(n) < C* / bound}
        std::size_t fewestActions{0};  ///< of any start-goal path; the bound is max(mustExpand, this)
        double bound{1.0};
    };

    /** For every SE(2) problem of @p cfg: runs LatticeAStar (its anchors define the lattice query)
     *  and computes the expansions that every focal search with @p bound and the dijkstra2d_turn
     *  anchor must make, whatever its guide. @throws avin::InputError for bad problems. */
    std::vector<FocalBoundRow> focalBounds(const BenchmarkConfig &cfg, double bound);

    /** The table of focalBounds(): per [problem] section, medians over its environments. */
    std::string formatFocalBounds(const std::vector<FocalBoundRow> &rows);

    /** The library version written to logs ("0.1.0" unless AVIN_VERSION is defined). */
    const char *avinVersion();
}  // namespace avin::planning
