// Planner plugins (dlopen, the ABI / OMPL handshake, clear errors) and an end-to-end run of the cfg
// benchmark runner: log -> ompl_benchmark_statistics -> SQLite database -> plots.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "avin/grid/error.h"
#include "avin/ompl/benchmark_runner.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/plugin.h"

using namespace avin::planning;
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace fs = std::filesystem;

namespace
{
    const bool quietOmpl = [] {
        ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
        return true;
    }();

    std::string inputError(const std::function<void()> &f)
    {
        try
        {
            f();
        }
        catch (const avin::InputError &e)
        {
            return e.what();
        }
        catch (const std::exception &e)
        {
            ADD_FAILURE() << "not an InputError: " << e.what();
            return "";
        }
        ADD_FAILURE() << "no exception";
        return "";
    }

    std::string tempDir(const std::string &name)
    {
        const auto d = fs::temp_directory_path() / ("avin_plugin_test_" + name);
        fs::remove_all(d);
        fs::create_directories(d);
        return d.string();
    }

    void writeFile(const std::string &path, const std::string &text)
    {
        std::ofstream(path) << text;
    }
    std::string readFile(const std::string &path)
    {
        std::ifstream in(path);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }

    /** Output of a query on an SQLite database (the sqlite3 CLI, else python3's sqlite3 module). */
    std::string sql(const std::string &db, const std::string &query)
    {
        const bool cli = std::system("command -v sqlite3 > /dev/null 2>&1") == 0;
        const std::string cmd = cli ? "sqlite3 -separator '|' '" + db + "' \"" + query + "\""
                                    : "/usr/bin/python3 -c \"import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); "
                                      "[print('|'.join('' if v is None else str(v) for v in r)) for r in c.execute(sys.argv[2])]\" '" +
                                          db + "' \"" + query + "\"";
        FILE *p = popen(cmd.c_str(), "r");
        if (p == nullptr)
            return "";
        std::string out;
        char buf[4096];
        std::size_t n;
        while ((n = fread(buf, 1, sizeof buf, p)) > 0)
            out.append(buf, n);
        pclose(p);
        while (!out.empty() && out.back() == '\n')
            out.pop_back();
        return out;
    }

    FootprintProblem freeProblem()
    {
        return FootprintProblem(avin::grid::OccupancyGrid(24, 24, 0.2), avin::grid::Footprint::centauro());
    }

#if defined(AVIN_TEST_PLUGIN_STRAIGHTLINE)
#define AVIN_HAVE_PLUGIN_FIXTURES 1
#endif
}  // namespace

#ifdef AVIN_HAVE_PLUGIN_FIXTURES

TEST(PluginTest, LoadsAPluginAndAllocatesItsPlanner)
{
    PlannerRegistry r = PlannerRegistry::withOmplPlanners();
    const PluginInfo info = loadPlannerPlugin(AVIN_TEST_PLUGIN_STRAIGHTLINE, r);
    EXPECT_EQ(info.name, "straightline_fixture");
    EXPECT_EQ(info.version, "1.0");
    ASSERT_EQ(info.keys, std::vector<std::string>{"straightline"});
    ASSERT_TRUE(r.contains("straightline"));
    EXPECT_EQ(r.entry("straightline").origin, "plugin " + fs::canonical(AVIN_TEST_PLUGIN_STRAIGHTLINE).string());

    auto problem = freeProblem();
    og::SimpleSetup ss(problem.spaceInformation());
    ss.setStartAndGoalStates(problem.state(1.5, 1.5, 0.0), problem.state(3.5, 3.0, 1.0));
    const auto planner = r.allocate("straightline", ss.getSpaceInformation());
    EXPECT_EQ(planner->getName(), "StraightLine");
    EXPECT_EQ(plannerParameterNames(*planner), std::vector<std::string>{"max_length"});
    setPlannerParameter(*planner, "max_length", "100");
    EXPECT_NE(inputError([&] { setPlannerParameter(*planner, "max_length", "far"); }).find("not a number"), std::string::npos);
    ss.setPlanner(planner);
    EXPECT_EQ(ss.solve(1.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(ss.getSolutionPath().getStateCount(), 2u);

    // Loading the same file again is a no-op.
    const PluginInfo again = loadPlannerPlugin(AVIN_TEST_PLUGIN_STRAIGHTLINE, r);
    EXPECT_EQ(again.keys, info.keys);
    EXPECT_EQ(r.pluginFiles().size(), 1u);
}

TEST(PluginTest, HandshakeRefusesAnotherAbiOrOmpl)
{
    PlannerRegistry r = PlannerRegistry::withOmplPlanners();
    const auto before = r.keys();
    std::string m = inputError([&] { loadPlannerPlugin(AVIN_TEST_PLUGIN_WRONG_ABI, r); });
    EXPECT_NE(m.find(AVIN_TEST_PLUGIN_WRONG_ABI), std::string::npos) << "names the file: " << m;
    EXPECT_NE(m.find("built for AVIN plugin ABI 999, but this program speaks ABI 1"), std::string::npos) << m;
    m = inputError([&] { loadPlannerPlugin(AVIN_TEST_PLUGIN_WRONG_OMPL, r); });
    EXPECT_NE(m.find("built against OMPL 1.4.2 (OMPL_VERSION_VALUE 1004002)"), std::string::npos) << m;
    EXPECT_NE(m.find("uses OMPL 1.5.2 (1005002)"), std::string::npos) << m;
    EXPECT_EQ(r.keys(), before) << "a refused plugin registers nothing";
    EXPECT_TRUE(r.pluginFiles().empty());
}

TEST(PluginTest, MissingFileSymbolOrLibrarySymbolsAreClearErrors)
{
    PlannerRegistry r = PlannerRegistry::withOmplPlanners();
    std::string m = inputError([&] { loadPlannerPlugin("/nonexistent/libnothing.so", r); });
    EXPECT_EQ(m, "/nonexistent/libnothing.so: planner plugin: no such file");
    m = inputError([&] { loadPlannerPlugin(AVIN_TEST_PLUGIN_NO_ENTRY, r); });
    EXPECT_NE(m.find("does not export 'avin_planner_plugin'"), std::string::npos) << m;
    m = inputError([&] { loadPlannerPlugin(AVIN_TEST_PLUGIN_UNRESOLVED, r); });
    EXPECT_NE(m.find("cannot load the library"), std::string::npos) << m;
    EXPECT_NE(m.find("avin_fixture_symbol_that_nothing_defines"), std::string::npos) << "RTLD_NOW: " << m;
    const std::string dir = tempDir("notelf");
    writeFile(dir + "/libfake.so", "not an ELF file\n");
    m = inputError([&] { loadPlannerPlugin(dir + "/libfake.so", r); });
    EXPECT_NE(m.find("cannot load the library"), std::string::npos) << m;
    m = inputError([&] { loadPlannerPlugin(dir, r); });
    EXPECT_NE(m.find("not a regular file"), std::string::npos) << m;
}

TEST(PluginTest, ACollidingKeyRegistersNothing)
{
    PlannerRegistry r = PlannerRegistry::withOmplPlanners();
    const std::string m = inputError([&] { loadPlannerPlugin(AVIN_TEST_PLUGIN_DUPLICATE, r); });
    EXPECT_NE(m.find("planner key 'rrtconnect' is already registered (by OMPL)"), std::string::npos) << m;
    EXPECT_FALSE(r.contains("straightline")) << "registration is all or nothing";
    EXPECT_EQ(r.entry("rrtconnect").origin, "OMPL");
}

TEST(PluginTest, PluginsFromTheCfgAndTheEnvironment)
{
    const std::string dir = tempDir("cfg");
    fs::copy_file(AVIN_TEST_PLUGIN_STRAIGHTLINE, dir + "/libstraight.so");
    const std::string body = "[problem]\ngenerate.kind = se2\ngenerate.size = 16\ngenerate.count = 1\n"
                             "[benchmark]\ntime_limit = 1\nmem_limit = 1000\nrun_count = 1\n";
    // [benchmark] plugins, relative to the cfg's directory.
    writeFile(dir + "/a.cfg", body + "plugins = libstraight.so\n[planner]\nstraightline =\nstraightline.max_length = 5\n");
    {
        PlannerRegistry r = PlannerRegistry::withDefaults();
        BenchmarkRunOptions o;
        o.pluginsFromEnvironment = false;
        const auto cfg = loadBenchmarkConfig(dir + "/a.cfg", r, o);
        ASSERT_EQ(cfg.planners.size(), 1u);
        EXPECT_EQ(cfg.planners[0].key, "straightline");
        EXPECT_TRUE(r.contains("straightline"));
    }
    // AVIN_PLANNER_PLUGINS (':'-separated, empty items ignored).
    writeFile(dir + "/b.cfg", body + "[planner]\nstraightline =\n");
    {
        ASSERT_EQ(setenv(AVIN_PLANNER_PLUGINS_ENV, (std::string("::") + AVIN_TEST_PLUGIN_STRAIGHTLINE + ":").c_str(), 1), 0);
        EXPECT_EQ(pluginFilesFromEnvironment(), std::vector<std::string>{AVIN_TEST_PLUGIN_STRAIGHTLINE});
        PlannerRegistry r = PlannerRegistry::withDefaults();
        const auto cfg = loadBenchmarkConfig(dir + "/b.cfg", r, BenchmarkRunOptions{});
        EXPECT_EQ(cfg.planners.at(0).key, "straightline");
        // Without the plugin, the key is unknown and the error lists the known ones.
        PlannerRegistry plain = PlannerRegistry::withDefaults();
        BenchmarkRunOptions noEnv;
        noEnv.pluginsFromEnvironment = false;
        const std::string m = inputError([&] { loadBenchmarkConfig(dir + "/b.cfg", plain, noEnv); });
        EXPECT_NE(m.find("unknown planner 'straightline'"), std::string::npos) << m;
        unsetenv(AVIN_PLANNER_PLUGINS_ENV);
    }
    // A missing plugin named by the cfg.
    writeFile(dir + "/c.cfg", body + "plugins = libmissing.so\n[planner]\nrrt =\n");
    PlannerRegistry r = PlannerRegistry::withDefaults();
    const std::string m = inputError([&] { loadBenchmarkConfig(dir + "/c.cfg", r, BenchmarkRunOptions{}); });
    EXPECT_NE(m.find("libmissing.so: planner plugin: no such file"), std::string::npos) << m;
}

#endif  // AVIN_HAVE_PLUGIN_FIXTURES

#ifdef AVIN_PLANNERS_PLUGIN
TEST(PluginTest, ShippedPluginRegistersThisLibrarysPlanners)
{
    PlannerRegistry r = PlannerRegistry::withOmplPlanners();
    const PluginInfo info = loadPlannerPlugin(AVIN_PLANNERS_PLUGIN, r);
    EXPECT_EQ(info.name, "avin_planners");
    for (const char *k : {"latticeastar", "grid2dastar"})
        EXPECT_TRUE(r.contains(k)) << k;
    auto problem = freeProblem();
    og::SimpleSetup ss(problem.spaceInformation());
    ss.setStartAndGoalStates(problem.state(1.5, 1.5, 0.0), problem.state(3.3, 3.1, 1.0));
    const auto planner = r.allocate("latticeastar", ss.getSpaceInformation());
    EXPECT_EQ(planner->getName(), "LatticeAStar");
    EXPECT_EQ(plannerParameterNames(*planner), (std::vector<std::string>{"heuristic", "weight"}));
    setPlannerParameter(*planner, "heuristic", "octile_turn");
    ss.setPlanner(planner);
    EXPECT_EQ(ss.solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_TRUE(ss.getSolutionPath().check());
    // Beside the built-ins (AVIN_PLANNER_PLUGINS=...libavin_planners_plugin.so, as documented):
    // the same planners from the same library are skipped, the built-in ones stay.
    PlannerRegistry full = PlannerRegistry::withDefaults();
    const auto before = full.keys();
    const PluginInfo beside = loadPlannerPlugin(AVIN_PLANNERS_PLUGIN, full);
    EXPECT_TRUE(beside.keys.empty());
    EXPECT_EQ(beside.skipped, info.keys);
    EXPECT_EQ(full.keys(), before);
    EXPECT_EQ(full.entry("latticeastar").origin, BUILTIN_ORIGIN);
    // The benchmark loader takes it too (it used to stop at "'latticeastar' is already registered").
    BenchmarkRunOptions o;
    o.pluginsFromEnvironment = false;
    o.plugins = {AVIN_PLANNERS_PLUGIN};
    PlannerRegistry again = PlannerRegistry::withDefaults();
    const std::string dir = tempDir("beside");
    std::ofstream(dir + "/p.cfg") << "[problem]\ngenerate.kind = se2\ngenerate.size = 16\ngenerate.count = 1\n"
                                     "[benchmark]\ntime_limit = 1\nmem_limit = 100\nrun_count = 1\n[planner]\nlatticeastar =\n";
    EXPECT_EQ(loadBenchmarkConfig(dir + "/p.cfg", again, o).planners.size(), 1u);
}
#endif

TEST(PluginRunnerTest, EndToEndGeneratedSe2ToDatabase)
{
    const std::string dir = tempDir("e2e");
    // 2 generated 16 x 16 SE(2) problems x (LatticeAStar, RRTConnect) x 2 runs, 1 s each.
    writeFile(dir + "/tiny.cfg", "[problem]\nname = tiny\ngenerate.kind = se2\ngenerate.size = 16\ngenerate.count = 2\n"
                                 "generate.seed = 5\n"
                                 "[benchmark]\ntime_limit = 1\nmem_limit = 4000\nrun_count = 2\nsimplify = 0\n"
                                 "save_paths = shortest\n"
                                 "[planner]\nlatticeastar =\nrrtconnect =\nproblem.longest_valid_segment_fraction = 0.02\n");
    PlannerRegistry registry = PlannerRegistry::withDefaults();
    BenchmarkRunOptions o;
    std::ostringstream progress;
    o.out = &progress;
    o.pluginsFromEnvironment = false;
    o.plotScript = std::string(AVIN_SOURCE_DIR) + "/scripts/plot_benchmark.py";
    if (!fs::exists("/usr/bin/ompl_benchmark_statistics"))
        GTEST_SKIP() << "ompl_benchmark_statistics (Debian package ompl-demos) is not installed";
    const auto cfg = loadBenchmarkConfig(dir + "/tiny.cfg", registry, o);
    const BenchmarkReport report = runBenchmark(cfg, registry, o);

    // One log per problem instance, named <cfg stem>_<instance>.log.
    ASSERT_EQ(report.logs, (std::vector<std::string>{dir + "/tiny_tiny_0.log", dir + "/tiny_tiny_1.log"}));
    const std::string log = readFile(report.logs[0]);
    EXPECT_EQ(log.rfind("OMPL version 1.5.2\nExperiment tiny_0\n", 0), 0u) << log.substr(0, 80);
    EXPECT_NE(log.find("avin_version TEXT = 0.1.0"), std::string::npos);
    // A progress line per run.
    std::size_t lines = 0;
    for (std::size_t p = progress.str().find("] tiny_"); p != std::string::npos; p = progress.str().find("] tiny_", p + 1))
        ++lines;
    EXPECT_EQ(lines, 8u) << progress.str();

    ASSERT_EQ(report.database, dir + "/tiny.db");
    const std::string db = report.database;
    EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM experiments"), "2");
    EXPECT_EQ(sql(db, "SELECT DISTINCT version FROM experiments"), "OMPL 1.5.2");
    EXPECT_EQ(sql(db, "SELECT DISTINCT avin_version FROM experiments"), "0.1.0");
    EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM runs"), "8") << "one row per run";
    // Our planners' progress properties land in the runs table; the FCL re-check too (of the raw
    // lattice paths: simplify = 0; OMPL's shortcuts, checked at the motion validator's coarser step,
    // can fail the denser FCL re-check).
    EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM runs JOIN plannerConfigs p ON runs.plannerid = p.id "
                      "WHERE p.name = 'geometric_LatticeAStar' AND expansions > 0 AND solved = 1 AND fcl_valid = 1"),
              "4");
    EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM runs JOIN plannerConfigs p ON runs.plannerid = p.id "
                      "WHERE p.name = 'geometric_RRTConnect' AND expansions IS NULL"),
              "4");
    EXPECT_EQ(sql(db, "SELECT COUNT(*) FROM runs WHERE solved = 1 AND fcl_valid IS NULL"), "0");
    // The per-planner problem.* context: RRTConnect ran with its own fraction, LatticeAStar with the problem's.
    EXPECT_NE(sql(db, "SELECT settings FROM plannerConfigs WHERE name = 'geometric_RRTConnect' LIMIT 1")
                  .find("longest_valid_segment_fraction = 0.02\n"),
              std::string::npos);
    EXPECT_EQ(sql(db, "SELECT settings FROM plannerConfigs WHERE name = 'geometric_LatticeAStar' LIMIT 1")
                  .find("longest_valid_segment_fraction = 0.02\n"),
              std::string::npos);

    // Summary rows, plots, shortest paths.
    ASSERT_EQ(report.instanceSummary.size(), 4u);
    for (const auto &s : report.instanceSummary)
    {
        EXPECT_EQ(s.runs, 2u);
        if (s.planner == "LatticeAStar")
        {
            EXPECT_EQ(s.successPercent, 100.0) << s.problem;
            EXPECT_GT(s.medianExpansions, 0.0);
            EXPECT_EQ(s.validPercent, 100.0);
        }
        else
            EXPECT_TRUE(std::isnan(s.medianExpansions));
    }
    // Per [problem] section: the generated set's two environments pooled.
    ASSERT_EQ(report.summary.size(), 2u);
    EXPECT_EQ(report.summary[0].problem, "tiny (2)");
    EXPECT_EQ(report.summary[0].planner, "LatticeAStar");
    EXPECT_EQ(report.summary[0].runs, 4u);
    EXPECT_EQ(report.summary[0].successPercent, 100.0);
    const std::string table = formatSummary(report.summary);
    EXPECT_NE(table.find("tiny (2)  LatticeAStar"), std::string::npos) << table;
    for (const char *p : {"_time.png", "_length.png", "_success.png", "_expansions.png"})
        EXPECT_TRUE(fs::exists(dir + "/tiny" + p)) << p << "; warnings: "
                                                    << (report.warnings.empty() ? "" : report.warnings[0]);
    EXPECT_TRUE(fs::exists(dir + "/tiny_tiny_0_LatticeAStar.path"));
    for (const auto &e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
}
