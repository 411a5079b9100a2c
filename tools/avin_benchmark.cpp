// avin_benchmark: runs an ompl_benchmark-style .cfg (OMPL.app's format + this library's extensions)
// with ompl::tools::Benchmark, and writes the logs, the SQLite database, PNG plots and a summary.
//
//   avin_benchmark benchmarks/configs/default.cfg
//   avin_benchmark --list-planners
//
// See docs/BENCHMARKING.md.
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>
#include <ompl/util/Console.h>

#include "avin/grid/error.h"
#include "avin/ompl/benchmark_runner.h"
#include "avin/ompl/plugin.h"

namespace
{
    namespace fs = std::filesystem;

    /** scripts/plot_benchmark.py: $AVIN_PLOT_SCRIPT, the path compiled in, or next to the executable. */
    std::string findPlotScript(const char *argv0)
    {
        if (const char *env = std::getenv("AVIN_PLOT_SCRIPT"))
            return env;
        std::vector<fs::path> candidates;
#ifdef AVIN_PLOT_SCRIPT
        candidates.emplace_back(AVIN_PLOT_SCRIPT);
#endif
        std::error_code ec;
        const fs::path exe = fs::canonical("/proc/self/exe", ec);
        const fs::path dir = ec ? fs::path(argv0).parent_path() : exe.parent_path();
        candidates.push_back(dir / "../share/avin_ompl/plot_benchmark.py");
        candidates.push_back(dir / "../scripts/plot_benchmark.py");
        candidates.push_back(dir / "../../scripts/plot_benchmark.py");
        for (const auto &c : candidates)
            if (fs::is_regular_file(c, ec))
                return fs::weakly_canonical(c, ec).string();
        return "";
    }
}  // namespace

int main(int argc, char **argv)
{
    CLI::App app{"avin_benchmark: run an ompl_benchmark .cfg (OMPL.app format + AVIN-OMPL extensions) with "
                 "ompl::tools::Benchmark; writes .log, SQLite .db, PNG plots and a summary table "
                 "(docs/BENCHMARKING.md)"};
    std::string cfgPath, output, plotScript, statistics = "/usr/bin/ompl_benchmark_statistics", python = "/usr/bin/python3";
    std::vector<std::string> plugins;
    bool listPlanners = false, noBuiltin = false, noEnvPlugins = false, noDb = false, noPlots = false, quiet = false,
         verbose = false, perInstance = false;
    double timeLimit = 0;
    unsigned runCount = 0;
    app.add_option("config", cfgPath, "benchmark config (.cfg)");
    app.add_flag("--list-planners", listPlanners, "list the planner keys (with plugins) and exit");
    app.add_option("--plugin", plugins, "load a planner plugin (.so) before the cfg's (repeatable)")
        ->allow_extra_args(false)
        ->expected(1)
        ->take_all();
    app.add_flag("--no-env-plugins", noEnvPlugins, "ignore " AVIN_PLANNER_PLUGINS_ENV);
    app.add_flag("--no-builtin-planners", noBuiltin,
                 "register only the stock OMPL planners (this library's then come from a plugin, e.g. "
                 "libavin_planners_plugin.so)");
    app.add_option("-o,--output", output, "log path (default: the cfg's [benchmark] output, or <cfg dir>/<cfg stem>.log)");
    app.add_option("--time-limit", timeLimit, "override [benchmark] time_limit [s]")->check(CLI::PositiveNumber);
    app.add_option("--run-count", runCount, "override [benchmark] run_count")->check(CLI::PositiveNumber);
    app.add_flag("--no-db", noDb, "do not build the SQLite database (nor the plots)");
    app.add_flag("--no-plots", noPlots, "do not draw the PNG plots");
    app.add_option("--statistics", statistics, "ompl_benchmark_statistics program")->capture_default_str();
    app.add_option("--plot-script", plotScript, "plot script (default: scripts/plot_benchmark.py, found next to the executable or via $AVIN_PLOT_SCRIPT)");
    app.add_option("--python", python, "python interpreter for the plot script (needs matplotlib)")->capture_default_str();
    app.add_flag("--per-instance", perInstance,
                 "also print the summary per problem instance (each environment of a generated set)");
    app.add_flag("-q,--quiet", quiet, "no per-run progress lines");
    double focalBound = 0.0;
    app.add_option("--focal-bound", focalBound,
                   "instead of the benchmark: for every SE(2) problem, the expansions that any focal search with "
                   "this bound and the dijkstra2d_turn anchor must make, whatever its guide, beside LatticeAStar's")
        ->check(CLI::Range(1.0, 100.0));
    app.add_flag("-v,--verbose", verbose, "OMPL's informational messages outside the runs");
    try
    {
        app.parse(argc, argv);
    }
    catch (const CLI::ParseError &e)
    {
        // --help is a "parse error" with status 0; every real one is bad input: status 2.
        return app.exit(e) == 0 ? 0 : 2;
    }

    ompl::msg::setLogLevel(verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_WARN);
    try
    {
        avin::planning::PlannerRegistry registry = noBuiltin ? avin::planning::PlannerRegistry::withOmplPlanners()
                                                             : avin::planning::PlannerRegistry::withDefaults();
        avin::planning::BenchmarkRunOptions options;
        options.out = quiet ? nullptr : &std::cout;
        options.plugins = plugins;
        options.pluginsFromEnvironment = !noEnvPlugins;
        options.output = output;
        if (timeLimit > 0)
            options.timeLimit = timeLimit;
        if (runCount > 0)
            options.runCount = runCount;
        options.statisticsProgram = noDb ? "" : statistics;
        options.python = python;
        options.plotScript = noPlots ? "" : (plotScript.empty() ? findPlotScript(argv[0]) : plotScript);

        if (listPlanners)
        {
            avin::planning::loadPlannerPlugins(plugins, registry);
            if (options.pluginsFromEnvironment)
                avin::planning::loadPlannerPlugins(avin::planning::pluginFilesFromEnvironment(), registry);
            if (!cfgPath.empty())
                avin::planning::loadBenchmarkConfig(cfgPath, registry, options);
            for (const auto &e : registry.entries())
                std::cout << e.first << std::string(e.first.size() < 22 ? 22 - e.first.size() : 1, ' ')
                          << e.second.description << (e.second.origin.rfind("plugin ", 0) == 0 ? "  [" + e.second.origin + "]" : "")
                          << "\n";
            return 0;
        }
        if (cfgPath.empty())
        {
            std::cerr << "avin_benchmark: a config file is required (see --help)\n";
            return 2;
        }
        if (!noPlots && !noDb && options.plotScript.empty())
            std::cerr << "avin_benchmark: warning: plot script not found (pass --plot-script or set AVIN_PLOT_SCRIPT); "
                         "no plots\n";

        const auto t0 = std::chrono::steady_clock::now();
        const auto cfg = avin::planning::loadBenchmarkConfig(cfgPath, registry, options);
        if (focalBound > 0.0)
        {
            std::cout << "focal search, bound " << focalBound
                      << ": lower bound on expansions (must expand = max(#{n : g*(n) + h(n) < C*/bound}, fewest actions of "
                         "any path), h = dijkstra2d_turn)\n"
                      << avin::planning::formatFocalBounds(avin::planning::focalBounds(cfg, focalBound));
            return 0;
        }
        const auto report = avin::planning::runBenchmark(cfg, registry, options);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

        if (perInstance)
            std::cout << "\n" << avin::planning::formatSummary(report.instanceSummary);
        std::cout << "\n" << avin::planning::formatSummary(report.summary) << "\n";
        for (const auto &l : report.logs)
            std::cout << "log:      " << l << "\n";
        if (!report.database.empty())
            std::cout << "database: " << report.database << "\n";
        for (const auto &p : report.plots)
            std::cout << "plot:     " << p << "\n";
        if (!report.paths.empty())
            std::cout << "paths:    " << report.paths.size() << " file(s), e.g. " << report.paths.front() << "\n";
        for (const auto &w : report.warnings)
            std::cerr << "avin_benchmark: warning: " << w << "\n";
        std::cout << "wall time: " << wall << " s\n";
        return 0;
    }
    catch (const avin::InputError &e)
    {
        std::cerr << "avin_benchmark: " << e.what() << "\n";
        return 2;
    }
    catch (const std::exception &e)
    {
        std::cerr << "avin_benchmark: error: " << e.what() << "\n";
        return 1;
    }
}
