// PlannerRegistry: keys -> planner types, strict planner parameters, problem.* parameters, and the
// cfg runner's up-front input checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <sys/stat.h>
#include <functional>
#include <typeinfo>

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/planners/AnytimePathShortening.h>
#include <ompl/geometric/planners/cforest/CForest.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/est/ProjEST.h>
#include <ompl/geometric/planners/fmt/BFMT.h>
#include <ompl/geometric/planners/fmt/FMT.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/pdst/PDST.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/prm/SPARS.h>
#include <ompl/geometric/planners/prm/SPARStwo.h>
#include <ompl/geometric/planners/rlrt/BiRLRT.h>
#include <ompl/geometric/planners/rlrt/RLRT.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/LazyLBTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/geometric/planners/sst/SST.h>
#include <ompl/geometric/planners/stride/STRIDE.h>
#include <ompl/util/Console.h>

#include "avin/grid/error.h"
#include "avin/ompl/benchmark_config.h"
#include "avin/ompl/benchmark_runner.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/grid2d_astar.h"
#include "avin/ompl/avin_guided_search.h"
#include "avin/ompl/avin_rollout.h"
#include "avin/ompl/grid2d_avin_rollout.h"
#include "avin/ompl/lattice_astar.h"
#include "avin/ompl/planner_registry.h"

using namespace avin::planning;
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{
    const bool quietOmpl = [] {
        ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
        return true;
    }();

    /** An SE(2) footprint problem on a free 24 x 24 map at 0.2 m. */
    FootprintProblem freeProblem()
    {
        return FootprintProblem(avin::grid::OccupancyGrid(24, 24, 0.2), avin::grid::Footprint::centauro());
    }

    /** The message of the avin::InputError @p f throws (fails the test if none). */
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
            ADD_FAILURE() << "not an InputError: " << typeid(e).name() << ": " << e.what();
            return "";
        }
        ADD_FAILURE() << "no exception";
        return "";
    }

    template <class T>
    bool isA(const ob::PlannerPtr &p)
    {
        return dynamic_cast<T *>(p.get()) != nullptr;
    }

    std::string tempDir(const std::string &name)
    {
        const auto d = std::filesystem::temp_directory_path() / ("avin_registry_test_" + name);
        std::filesystem::remove_all(d);
        std::filesystem::create_directories(d);
        return d.string();
    }
}  // namespace

TEST(RegistryTest, KnownKeysAllocatePlannersOfTheRightType)
{
    const auto problem = freeProblem();
    const auto &si = problem.spaceInformation();
    const PlannerRegistry r = PlannerRegistry::withDefaults();
    const std::vector<std::pair<std::string, std::function<bool(const ob::PlannerPtr &)>>> expected = {
        {"rrtconnect", isA<og::RRTConnect>},
        {"rrt", isA<og::RRT>},
        {"lazyrrt", isA<og::LazyRRT>},
        {"rrtstar", isA<og::RRTstar>},
        {"informedrrtstar", isA<og::InformedRRTstar>},
        {"sorrtstar", isA<og::SORRTstar>},
        {"rrtsharp", isA<og::RRTsharp>},
        {"rrtxstatic", isA<og::RRTXstatic>},
        {"trrt", isA<og::TRRT>},
        {"bitrrt", isA<og::BiTRRT>},
        {"lbtrrt", isA<og::LBTRRT>},
        {"lazylbtrrt", isA<og::LazyLBTRRT>},
        {"bitstar", isA<og::BITstar>},
        {"abitstar", isA<og::ABITstar>},
        {"aitstar", isA<og::AITstar>},
        {"fmt", isA<og::FMT>},
        {"bfmt", isA<og::BFMT>},
        {"prm", isA<og::PRM>},
        {"prmstar", isA<og::PRMstar>},
        {"lazyprm", isA<og::LazyPRM>},
        {"lazyprmstar", isA<og::LazyPRMstar>},
        {"spars", isA<og::SPARS>},
        {"spars2", isA<og::SPARStwo>},
        {"kpiece", isA<og::KPIECE1>},
        {"bkpiece", isA<og::BKPIECE1>},
        {"lbkpiece", isA<og::LBKPIECE1>},
        {"est", isA<og::EST>},
        {"biest", isA<og::BiEST>},
        {"projest", isA<og::ProjEST>},
        {"sbl", isA<og::SBL>},
        {"stride", isA<og::STRIDE>},
        {"pdst", isA<og::PDST>},
        {"sst", isA<og::SST>},
        {"rlrt", isA<og::RLRT>},
        {"birlrt", isA<og::BiRLRT>},
        {"anytimepathshortening", isA<og::AnytimePathShortening>},
        {"cforest", isA<og::CForest>},
        {"latticeastar", isA<LatticeAStar>},
        {"grid2dastar", isA<Grid2DAStar>},
        {"avinguided", isA<avin::planning::AVINGuidedSearch>},
        {"avinrollout", isA<avin::planning::AVINRollout>},
        {"grid2davinrollout", isA<avin::planning::Grid2DAVINRollout>},
    };
    // Every stock OMPL key has a type check here, and this library's five planners.
    EXPECT_EQ(PlannerRegistry::withOmplPlanners().keys().size(), expected.size() - 5);
    for (const auto &[key, check] : expected)
    {
        ASSERT_TRUE(r.contains(key)) << key;
        const auto p = r.allocate(key, si);
        EXPECT_TRUE(check(p)) << key << " allocated " << p->getName();
        EXPECT_EQ(p->getSpaceInformation(), si) << key;
        EXPECT_FALSE(r.entry(key).description.empty()) << key;
    }
    // Every OMPL.app 1.5.2 key (its known-list) is here, plus the ones it could not select.
    for (const char *k : {"rrtconnect", "lazyrrt", "lazyprm", "kpiece", "bkpiece", "lbkpiece", "est", "biest", "projest",
                          "sbl", "prm", "rrt", "bitstar", "rrtxstatic", "stride", "pdst", "rrtstar", "prmstar",
                          "lazyprmstar", "spars", "spars2", "sst", "lbtrrt", "lazylbtrrt", "trrt", "fmt", "bfmt",
                          "anytimepathshortening", "cforest", "abitstar", "aitstar"})
        EXPECT_TRUE(r.contains(k)) << k;
    EXPECT_EQ(r.entry("rrtconnect").origin, "OMPL");
    EXPECT_EQ(r.entry("latticeastar").origin, "AVIN-OMPL");
    EXPECT_FALSE(PlannerRegistry::withOmplPlanners().contains("latticeastar"));
}

TEST(RegistryTest, UnknownKeyListsTheKnownOnes)
{
    const auto problem = freeProblem();
    const PlannerRegistry r = PlannerRegistry::withDefaults();
    const std::string msg = inputError([&] { r.allocate("rrtconect", problem.spaceInformation()); });
    EXPECT_NE(msg.find("unknown planner 'rrtconect'"), std::string::npos) << msg;
    for (const char *k : {"rrtconnect", "bitstar", "latticeastar", "grid2dastar", "avinguided", "avinrollout", "grid2davinrollout"})
        EXPECT_NE(msg.find(k), std::string::npos) << k << " not listed: " << msg;
    // Exact keys: no OMPL.app-style prefix matching.
    EXPECT_FALSE(r.contains("rrtc"));
    EXPECT_NE(inputError([&] { r.entry("RRTConnect"); }).find("unknown planner"), std::string::npos);
}

TEST(RegistryTest, AddIsOneLineAndRejectsBadOrDuplicateKeys)
{
    PlannerRegistry r = PlannerRegistry::withOmplPlanners();
    r.add<og::RRT>("myrrt", "an RRT under another key");
    EXPECT_TRUE(r.contains("myrrt"));
    EXPECT_NE(inputError([&] { r.add<og::RRT>("rrtconnect", "x"); }).find("'rrtconnect' is already registered (by OMPL)"),
              std::string::npos);
    EXPECT_NE(inputError([&] { r.add<og::RRT>("MyRRT", "x"); }).find("lowercase"), std::string::npos);
    EXPECT_NE(inputError([&] { r.add<og::RRT>("my.rrt", "x"); }).find("lowercase letters, digits"), std::string::npos);
    EXPECT_NE(inputError([&] { r.add<og::RRT>("problem", "x"); }).find("reserved"), std::string::npos);
    EXPECT_NE(inputError([&] { r.add("nullrrt", "x", ob::PlannerAllocator()); }).find("no allocator"), std::string::npos);
    r.add("broken", "returns null", [](const ob::SpaceInformationPtr &) { return ob::PlannerPtr(); });
    const auto problem = freeProblem();
    EXPECT_THROW(r.allocate("broken", problem.spaceInformation()), avin::Error);
}

TEST(RegistryParamsTest, UnknownParameterListsTheDeclaredOnes)
{
    const auto problem = freeProblem();
    const auto p = PlannerRegistry::withDefaults().allocate("rrtconnect", problem.spaceInformation());
    const std::string msg = inputError([&] { setPlannerParameter(*p, "rang", "1.0", "x.cfg", 12); });
    EXPECT_EQ(msg.rfind("x.cfg:line 12: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("no parameter 'rang'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("range"), std::string::npos) << msg;
    EXPECT_NE(msg.find("intermediate_states"), std::string::npos) << msg;
    const auto l = PlannerRegistry::withDefaults().allocate("latticeastar", problem.spaceInformation());
    const std::string m2 = inputError([&] { setPlannerParameter(*l, "heuristc", "octile"); });
    EXPECT_NE(m2.find("heuristic, weight"), std::string::npos) << m2;
}

TEST(RegistryParamsTest, BadValuesAreErrorsNotWarningsOrCrashes)
{
    const auto problem = freeProblem();
    const PlannerRegistry r = PlannerRegistry::withDefaults();
    const auto rrtc = std::dynamic_pointer_cast<og::RRTConnect>(r.allocate("rrtconnect", problem.spaceInformation()));
    const auto bit = std::dynamic_pointer_cast<og::BITstar>(r.allocate("bitstar", problem.spaceInformation()));
    const auto lat = std::dynamic_pointer_cast<LatticeAStar>(r.allocate("latticeastar", problem.spaceInformation()));
    ASSERT_TRUE(rrtc && bit && lat);

    // A double: OMPL's setParam throws ompl::Exception for "abc"; we report an InputError.
    for (const char *v : {"abc", "1.5abc", "", "nan", "inf", "1e999"})
        EXPECT_NE(inputError([&] { setPlannerParameter(*rrtc, "range", v); }).find("parameter 'range'"), std::string::npos)
            << v;
    setPlannerParameter(*rrtc, "range", " 2.5 ");
    EXPECT_DOUBLE_EQ(rrtc->getRange(), 2.5);

    // A bool: OMPL turns "abc" into true.
    EXPECT_NE(inputError([&] { setPlannerParameter(*bit, "use_graph_pruning", "abc"); }).find("not a boolean"),
              std::string::npos);
    setPlannerParameter(*bit, "use_graph_pruning", "false");
    EXPECT_FALSE(bit->getPruning());
    setPlannerParameter(*bit, "use_graph_pruning", "1");
    EXPECT_TRUE(bit->getPruning());

    // An unsigned: OMPL wraps "-5" and truncates "1.5".
    for (const char *v : {"-5", "1.5", "99999999999999999999", "x"})
        EXPECT_NE(inputError([&] { setPlannerParameter(*bit, "samples_per_batch", v); }).find("samples_per_batch"),
                  std::string::npos)
            << v;
    setPlannerParameter(*bit, "samples_per_batch", "250");
    EXPECT_EQ(bit->getSamplesPerBatch(), 250u);

    // Values the planner's setter rejects (std::invalid_argument -> setParam returns false).
    const std::string m = inputError([&] { setPlannerParameter(*lat, "heuristic", "manhattan"); });
    EXPECT_NE(m.find("rejected"), std::string::npos) << m;
    EXPECT_NE(m.find("dijkstra2d_turn"), std::string::npos) << "the range suggestion: " << m;
    EXPECT_NE(inputError([&] { setPlannerParameter(*lat, "weight", "0.5"); }).find("rejected"), std::string::npos);
    setPlannerParameter(*lat, "heuristic", "octile");
    setPlannerParameter(*lat, "weight", "1.5");
    EXPECT_EQ(lat->getHeuristic(), "octile");
    EXPECT_DOUBLE_EQ(lat->getWeight(), 1.5);
}

TEST(RegistryParamsTest, ConfigurePlannerFromACfgEntry)
{
    const auto problem = freeProblem();
    const PlannerRegistry r = PlannerRegistry::withDefaults();
    const std::string cfg = "[problem]\nworld = m.yaml\nstart.x = 1\nstart.y = 1\nstart.theta = 0\ngoal.x = 2\n"
                            "goal.y = 2\ngoal.theta = 0\n[benchmark]\ntime_limit = 1\nmem_limit = 100\nrun_count = 1\n"
                            "[planner]\nrrtconnect.range = 3\nrrtconnect.name = RRTC-3\nbitstar =\nbitstar.samples_per_batch = -1\n";
    const auto c = parseBenchmarkConfig(cfg, "t.cfg", ".", r.keys());
    ASSERT_EQ(c.planners.size(), 2u);
    const auto p = configurePlanner(r, c.planners[0], problem.spaceInformation(), c.path);
    EXPECT_EQ(p->getName(), "RRTC-3");
    EXPECT_DOUBLE_EQ(std::dynamic_pointer_cast<og::RRTConnect>(p)->getRange(), 3.0);
    const std::string m = inputError([&] { configurePlanner(r, c.planners[1], problem.spaceInformation(), c.path); });
    EXPECT_EQ(m.rfind("t.cfg:line 17: ", 0), 0u) << m;
}

TEST(RegistryProblemParamsTest, SpaceInformationParametersApplyAndTakeEffect)
{
    const auto problem = freeProblem();
    const auto &si = problem.spaceInformation();
    const auto &space = si->getStateSpace();
    ProblemParameters params(si);
    const auto before = params.save();
    params.set("longest_valid_segment_fraction", "0.05");
    EXPECT_DOUBLE_EQ(space->getLongestValidSegmentFraction(), 0.05);
    // OMPL 1.5.2 only recomputes the segment length in setup(): it must have taken effect.
    EXPECT_NEAR(space->getLongestValidSegmentLength(), 0.05 * space->getMaximumExtent(), 1e-9);
    params.set("valid_segment_count_factor", "3");
    EXPECT_EQ(space->getValidSegmentCountFactor(), 3u);
    params.set("projection.cellsize_factor", "2");
    params.set("sampler", "gaussian");
    params.restore(before);
    EXPECT_EQ(space->getLongestValidSegmentFraction(), before.longestValidSegmentFraction);  // exact, not via text
    EXPECT_NEAR(space->getLongestValidSegmentLength(),
                before.longestValidSegmentFraction * space->getMaximumExtent(), 1e-12);
    EXPECT_EQ(space->getValidSegmentCountFactor(), before.validSegmentCountFactor);
    EXPECT_EQ(space->getDefaultProjection()->getCellSizes(), before.cellSizes);
    EXPECT_EQ(params.save().sampler, "");
}

TEST(RegistryProblemParamsTest, UnknownOrBadProblemParametersAreRejected)
{
    const auto problem = freeProblem();
    auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(problem.spaceInformation());
    ProblemParameters params(problem.spaceInformation(), objective);
    const std::string m = inputError([&] { params.set("longest_valid_segment", "0.1", "p.cfg", 7); });
    EXPECT_EQ(m.rfind("p.cfg:line 7: ", 0), 0u) << m;
    for (const char *k : {"longest_valid_segment_fraction", "valid_segment_count_factor", "projection.cellsize_factor",
                          "sampler", "objective.threshold"})
        EXPECT_NE(m.find(k), std::string::npos) << k << " not listed: " << m;
    EXPECT_NE(inputError([&] { params.set("longest_valid_segment_fraction", "abc"); }).find("not a number"),
              std::string::npos);
    // OMPL throws ompl::Exception for a fraction outside (0, 1): reported as rejected.
    EXPECT_NE(inputError([&] { params.set("longest_valid_segment_fraction", "2"); }).find("rejected"), std::string::npos);
    EXPECT_NE(inputError([&] { params.set("valid_segment_count_factor", "-1"); }).find("non-negative"), std::string::npos);
    EXPECT_NE(inputError([&] { params.set("sampler", "random"); }).find("obstacle_based"), std::string::npos);
    params.set("objective.threshold", "12.5");
    EXPECT_DOUBLE_EQ(objective->getCostThreshold().value(), 12.5);
    EXPECT_NE(inputError([&] { params.set("objective.threshold", "x"); }).find("objective.threshold"), std::string::npos);
}

TEST(RegistryRunnerTest, CfgInputErrorsAreReportedBeforeAnyRun)
{
    const std::string dir = tempDir("errors");
    const PlannerRegistry r = PlannerRegistry::withDefaults();
    const std::string head = "[problem]\ngenerate.kind = se2\ngenerate.size = 16\ngenerate.count = 1\n";
    const std::string bench = "[benchmark]\ntime_limit = 1\nmem_limit = 1000\nrun_count = 1\noutput = " + dir + "\n";
    BenchmarkRunOptions o;
    o.statisticsProgram = "";
    auto run = [&](const std::string &text) {
        const auto c = parseBenchmarkConfig(text, dir + "/e.cfg", dir, r.keys());
        runBenchmark(c, r, o);
    };
    // problem-level: an undeclared [problem] key is a problem.* parameter; unknown ones are errors.
    std::string m = inputError([&] { run(head + "map.resolution = 0.05\n" + bench + "[planner]\nrrtconnect =\n"); });
    EXPECT_NE(m.find("line 5"), std::string::npos) << m;
    EXPECT_NE(m.find("problem.map.resolution"), std::string::npos) << m;
    EXPECT_NE(m.find("longest_valid_segment_fraction"), std::string::npos) << m;
    // per planner
    m = inputError([&] { run(head + bench + "[planner]\nrrtconnect =\nproblem.valid_segment_count_factor = x\n"); });
    EXPECT_NE(m.find("line 12"), std::string::npos) << m;
    m = inputError([&] { run(head + bench + "[planner]\nlatticeastar.weight = 0\n"); });
    EXPECT_NE(m.find("line 11"), std::string::npos) << m;
    EXPECT_FALSE(std::filesystem::exists(dir + "/e.log")) << "nothing may run after an input error";
    // A start in collision is named.
    const std::string blocked = "[problem]\nworld = " + std::string(AVIN_SOURCE_DIR) +
                                "/maps/depot.yaml\nstart.x = 0.1\nstart.y = 0.1\nstart.theta = 0\n"
                                "goal.x = 5\ngoal.y = 5\ngoal.theta = 0\n";
    m = inputError([&] { run(blocked + bench + "[planner]\nrrtconnect =\n"); });
    EXPECT_NE(m.find("start (0.100, 0.100, 0.000)"), std::string::npos) << m;
}

TEST(RegistryRunnerTest, ModelsNamesAndOutputFoldersAreCheckedBeforeAnyRun)
{
    const std::string dir = tempDir("preflight");
    const PlannerRegistry r = PlannerRegistry::withDefaults();
    const std::string head = "[problem]\ngenerate.kind = se2\ngenerate.size = 16\ngenerate.count = 1\n";
    auto bench = [&](const std::string &output) {
        return "[benchmark]\ntime_limit = 1\nmem_limit = 1000\nrun_count = 1\nsave_paths = all\noutput = " + output + "\n";
    };
    BenchmarkRunOptions o;
    o.statisticsProgram = "";
    auto run = [&](const std::string &text) {
        const auto c = parseBenchmarkConfig(text, dir + "/e.cfg", dir, r.keys());
        return runBenchmark(c, r, o);
    };
    std::ofstream(dir + "/garbage.pt") << "not a model";
    // A model that cannot be loaded is an error naming the cfg line before the first run, not a
    // column of crashed runs with exit status 0.
    std::string m = inputError([&] { run(head + bench(dir + "/e.log") + "[planner]\navinguided.model = garbage.pt\n"); });
    EXPECT_NE(m.find("line 12"), std::string::npos) << m;
    EXPECT_NE(m.find("garbage.pt"), std::string::npos) << m;
    m = inputError([&] { run(head + bench(dir + "/e.log") + "[planner]\navinrollout.model = missing.pt\n"); });
    EXPECT_NE(m.find("line 12"), std::string::npos) << m;
    EXPECT_NE(m.find("missing.pt"), std::string::npos) << m;
    // Names go into the log and the SQLite database as text.
    m = inputError([&] { run(head + bench(dir + "/e.log") + "[planner]\nlatticeastar =\nlatticeastar.name = A\xff\n"); });
    EXPECT_NE(m.find("UTF-8"), std::string::npos) << m;
    EXPECT_FALSE(std::filesystem::exists(dir + "/e.log")) << "nothing may run after an input error";
    // An output folder that does not exist yet is made before the first run: no .path file is lost.
    const BenchmarkReport report = run(head + bench(dir + "/new/deeper/run.log") + "[planner]\nlatticeastar =\n");
    ASSERT_EQ(report.paths.size(), 1u);
    EXPECT_TRUE(std::filesystem::is_regular_file(report.paths[0])) << report.paths[0];
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/new/deeper/run.log"));
    // A file where the folder should be is named.
    std::ofstream(dir + "/blocker") << "x";
    m = inputError([&] { run(head + bench(dir + "/blocker/run.log") + "[planner]\nlatticeastar =\n"); });
    EXPECT_NE(m.find("output folder"), std::string::npos) << m;
}

TEST(RegistryRunnerTest, ACfgThatIsNotARegularFileIsRefusedWithoutBlocking)
{
    const std::string dir = tempDir("fifo");
    PlannerRegistry r = PlannerRegistry::withDefaults();
    ASSERT_EQ(::mkfifo((dir + "/pipe.cfg").c_str(), 0600), 0);
    BenchmarkRunOptions o;
    o.pluginsFromEnvironment = false;
    for (const std::string &p : {dir + "/pipe.cfg", dir, std::string("/dev/zero")})
    {
        const std::string m = inputError([&] { loadBenchmarkConfig(p, r, o); });
        EXPECT_NE(m.find("not a regular file"), std::string::npos) << m;
    }
}
