// The ompl_benchmark .cfg reader: OMPL.app's semantics key by key, and clear errors for malformed files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "avin/grid/error.h"
#include "avin/ompl/benchmark_config.h"
#include "avin/ompl/benchmark_runner.h"
#include "avin/ompl/grid2d_problem.h"

using namespace avin::planning;

namespace
{
    const std::vector<std::string> KNOWN = {"rrtconnect", "rrt", "kpiece", "prmstar", "latticeastar", "avinguided"};

    const char *BASE = R"(
# a comment
[problem]
name = corridor
world = maps/depot.yaml   # trailing comment
start.x = 1.0
start.y = 2
start.theta = 0
goal.x = 10
goal.y = 3.5
goal.theta = 1.5708
volume.min.x = 0
volume.min.y = 0
volume.max.x = 30
volume.max.y = 15
threshold = 0.01
longest_valid_segment_fraction = 0.02
[benchmark]
time_limit = 2.5
mem_limit = 1000
run_count = 3
output = results
save_paths = shortest
simplify = 1
[planner]
rrtconnect.range = 5
kpiece =
problem.longest_valid_segment_fraction = 0.2
kpiece =
kpiece.name = KPIECE-fine
latticeastar =
latticeastar.heuristic = octile
)";

    BenchmarkConfig parse(const std::string &text)
    {
        return parseBenchmarkConfig(text, "/cfgs/test.cfg", "/cfgs", KNOWN);
    }

    /** Expects an InputError whose message has the file, "line N" (if N > 0) and @p hint. */
    void expectError(const std::string &text, int line, const std::string &hint)
    {
        try
        {
            parse(text);
            ADD_FAILURE() << "accepted; expected: " << hint;
        }
        catch (const avin::InputError &e)
        {
            const std::string m = e.what();
            EXPECT_NE(m.find("/cfgs/test.cfg"), std::string::npos) << m;
            if (line > 0)
            {
                EXPECT_NE(m.find("line " + std::to_string(line)), std::string::npos) << m;
            }
            EXPECT_NE(m.find(hint), std::string::npos) << m;
        }
    }

    std::string replaceLine(std::string text, const std::string &from, const std::string &to)
    {
        const auto p = text.find(from);
        EXPECT_NE(p, std::string::npos) << from;
        return text.replace(p, from.size(), to);
    }
}  // namespace

TEST(BenchmarkConfig, ProblemKeys)
{
    const auto cfg = parse(BASE);
    ASSERT_EQ(cfg.problems.size(), 1u);
    const auto &p = cfg.problems[0];
    EXPECT_EQ(p.name, "corridor");
    EXPECT_EQ(p.world, "/cfgs/maps/depot.yaml");  // relative to the cfg's directory
    ASSERT_TRUE(p.start && p.goal);
    EXPECT_DOUBLE_EQ(p.start->x, 1.0);
    EXPECT_DOUBLE_EQ(p.start->y, 2.0);
    EXPECT_DOUBLE_EQ(p.goal->theta, 1.5708);
    ASSERT_TRUE(p.volume);
    EXPECT_DOUBLE_EQ(p.volume->second.x, 30);
    EXPECT_DOUBLE_EQ(p.threshold, 0.01);
    EXPECT_EQ(p.statespace, "se2");
    // Undeclared problem keys are SpaceInformation parameters for all planners.
    ASSERT_EQ(p.context.size(), 1u);
    EXPECT_EQ(p.context[0].first, "longest_valid_segment_fraction");
    EXPECT_EQ(p.context[0].second.value, "0.02");
}

TEST(BenchmarkConfig, BenchmarkKeys)
{
    const auto cfg = parse(BASE);
    EXPECT_DOUBLE_EQ(cfg.benchmark.timeLimit, 2.5);
    EXPECT_DOUBLE_EQ(cfg.benchmark.memLimit, 1000);
    EXPECT_EQ(cfg.benchmark.runCount, 3u);
    EXPECT_EQ(cfg.benchmark.output, "/cfgs/results/test.log");  // <output dir>/<cfg stem>.log
    EXPECT_EQ(cfg.benchmark.savePaths, "shortest");
    EXPECT_TRUE(cfg.benchmark.simplify);
    // Default log: beside the cfg.
    const auto def = parse(replaceLine(BASE, "output = results\n", ""));
    EXPECT_EQ(def.benchmark.output, "/cfgs/test.log");
}

TEST(BenchmarkConfig, PlannerInstancesParametersNamesAndContext)
{
    const auto cfg = parse(BASE);
    ASSERT_EQ(cfg.planners.size(), 4u);
    // rrtconnect.range before any rrtconnect= creates the instance.
    EXPECT_EQ(cfg.planners[0].key, "rrtconnect");
    ASSERT_EQ(cfg.planners[0].params.size(), 1u);
    EXPECT_EQ(cfg.planners[0].params[0].first, "range");
    // 'kpiece =' twice makes two instances; problem.* after the first belongs to it.
    EXPECT_EQ(cfg.planners[1].key, "kpiece");
    ASSERT_EQ(cfg.planners[1].context.size(), 1u);
    EXPECT_EQ(cfg.planners[1].context[0].first, "longest_valid_segment_fraction");
    EXPECT_EQ(cfg.planners[1].name, "");
    // kpiece.name applies to the last instance.
    EXPECT_EQ(cfg.planners[2].key, "kpiece");
    EXPECT_EQ(cfg.planners[2].name, "KPIECE-fine");
    EXPECT_TRUE(cfg.planners[2].context.empty());
    EXPECT_EQ(cfg.planners[3].key, "latticeastar");
    EXPECT_EQ(cfg.planners[3].params[0].second.value, "octile");
    EXPECT_EQ(cfg.planners[3].params[0].second.line, 32);
}

TEST(BenchmarkConfig, ContextBeforeTheFirstInstanceGoesToIt)
{
    const auto cfg = parse(replaceLine(BASE, "[planner]\n", "[planner]\nproblem.valid_segment_count_factor = 2\n"));
    ASSERT_EQ(cfg.planners[0].context.size(), 1u);
    EXPECT_EQ(cfg.planners[0].context[0].first, "valid_segment_count_factor");
}

TEST(BenchmarkConfig, SeveralProblemsAndGeneratedSets)
{
    std::string text = BASE;
    text += "[problem]\ngenerate.kind = se2\ngenerate.size = 32\ngenerate.count = 5\ngenerate.seed = 7\n";
    text += "[problem]\ngenerate.kind = maze2d\ngenerate.size = 16\n";
    const auto cfg = parse(text);
    ASSERT_EQ(cfg.problems.size(), 3u);
    ASSERT_TRUE(cfg.problems[1].generate);
    EXPECT_EQ(cfg.problems[1].generate->count, 5);
    EXPECT_EQ(cfg.problems[1].generate->seed, 7u);
    EXPECT_EQ(cfg.problems[1].statespace, "se2");
    EXPECT_EQ(cfg.problems[2].statespace, "realvector2");  // a 2D set defaults to the 2D state space
    EXPECT_EQ(cfg.problems[2].name, "maze2d_16");
    EXPECT_FALSE(cfg.problems[2].cornerCutting);
    const auto cc = parse(text + "corner_cutting = 1\n");
    EXPECT_TRUE(cc.problems[2].cornerCutting);
    // The hard set's worlds: SE(2), with the expansion filter.
    const auto hard = parse(std::string(BASE) +
                            "[problem]\ngenerate.kind = rooms\ngenerate.size = 256\ngenerate.min_expansions = 100000\n");
    ASSERT_TRUE(hard.problems[1].generate);
    EXPECT_EQ(hard.problems[1].generate->kind, "rooms");
    EXPECT_EQ(hard.problems[1].generate->minExpansions, 100000);
    EXPECT_EQ(hard.problems[1].statespace, "se2");
}

// corner_cutting = 1 builds the authors' 2D world: the problems' motion validator cuts corners.
TEST(BenchmarkConfig, CornerCuttingBuildsProblemsWithThatRule)
{
    for (const bool cuts : {false, true})
    {
        std::string text = BASE;
        text += "[problem]\nname = cc\ngenerate.kind = grid2d\ngenerate.size = 16\ngenerate.count = 3\n";
        if (cuts)
            text += "corner_cutting = 1\n";
        const auto cfg = parse(text);
        const auto built = avin::planning::buildProblems(cfg.problems[1], "/cfgs/test.cfg");
        ASSERT_EQ(built.size(), 3u);
        for (const auto &bp : built)
        {
            const auto mv = std::dynamic_pointer_cast<avin::planning::GridMotionValidator>(
                bp.setup->getSpaceInformation()->getMotionValidator());
            ASSERT_TRUE(mv) << bp.name;
            EXPECT_EQ(mv->getAllowCornerCutting(), cuts) << bp.name;
        }
    }
}

TEST(BenchmarkConfig, MalformedFilesGiveClearErrors)
{
    expectError(replaceLine(BASE, "[benchmark]", "[benchmrak]"), 18, "unknown section [benchmrak]");
    expectError(replaceLine(BASE, "kpiece =\nproblem", "kpeice =\nproblem"), 27, "unknown planner 'kpeice'");
    expectError(replaceLine(BASE, "kpiece =\nproblem", "kpeice =\nproblem"), 27, "known: rrtconnect");
    expectError(replaceLine(BASE, "time_limit = 2.5", "time_limit = 2.5s"), 19, "not a finite number");
    expectError(replaceLine(BASE, "time_limit = 2.5", "time_limit = nan"), 19, "not a finite number");
    expectError(replaceLine(BASE, "time_limit = 2.5", "time_limit = -1"), 19, "must be > 0");
    expectError(replaceLine(BASE, "run_count = 3", "run_count = 2.5"), 21, "not an integer");
    expectError(replaceLine(BASE, "run_count = 3\n", ""), 0, "run_count is required");
    expectError(replaceLine(BASE, "mem_limit = 1000\n", ""), 0, "mem_limit is required");
    expectError(replaceLine(BASE, "simplify = 1", "simplify = yes"), 24, "simplify must be 0 or 1");
    expectError(replaceLine(BASE, "save_paths = shortest", "save_paths = some"), 23, "save_paths 'some'");
    expectError(replaceLine(BASE, "output = results", "outptu = results"), 22, "unknown [benchmark] key 'outptu'");
    expectError(replaceLine(BASE, "start.x = 1.0\n", ""), 3, "start.x, start.y, goal.x and goal.y are all required");
    expectError(replaceLine(BASE, "goal.theta = 1.5708\n", ""), 3, "goal.theta is required");
    expectError(replaceLine(BASE, "start.y = 2\n", "start.y = 2\nstart.y = 3\n"), 8, "given twice");
    expectError(replaceLine(BASE, "start.y = 2\n", "start.y = 2\nstart.z = 3\n"), 8, "only 2D/SE(2)");
    expectError(replaceLine(BASE, "volume.max.y = 15\n", ""), 3, "volume needs all of");
    expectError(replaceLine(BASE, "volume.max.y = 15", "volume.max.y = -15"), 3, "min must be below max");
    expectError(replaceLine(BASE, "world = maps/depot.yaml   # trailing comment\n", ""), 3, "world is required");
    expectError(replaceLine(BASE, "name = corridor", "name corridor"), 4, "expected 'key = value'");
    expectError(replaceLine(BASE, "[problem]", "[problem"), 3, "malformed section header");
    expectError(std::string("time_limit = 1\n") + BASE, 1, "before any section");
    expectError(replaceLine(BASE, "kpiece.name = KPIECE-fine", "kpiece.name ="), 30, "needs a value");
    expectError(replaceLine(BASE, "latticeastar =\n", "latticeastar = yes\n"), 31, "takes no value");
    expectError(replaceLine(BASE, "latticeastar.heuristic = octile", "latticeastar.heuristic = octile\nlatticeastar.heuristic = zero"),
                33, "set twice");
    expectError(std::string(BASE) + "[problem]\nworld=a.map\nstatespace = dubins\nstart.x=0\nstart.y=0\ngoal.x=1\ngoal.y=1\n",
                35, "statespace 'dubins' is not supported");
    expectError(replaceLine(BASE, "[planner]", "[planner]\n[benchmark]\ntime_limit=1\nmem_limit=1\nrun_count=1"), 26,
                "a second [benchmark] section");
    expectError(std::string("[problem]\nworld=x.map\nstart.x=0\nstart.y=0\ngoal.x=1\ngoal.y=1\nstatespace=realvector2\n") +
                    "[benchmark]\ntime_limit=1\nmem_limit=1\nrun_count=1\n",
                0, "no planner");
    expectError(std::string(BASE) + "[problem]\ngenerate.kind = grid2d\ncorner_cutting = 2\n", 35, "corner_cutting");
    expectError(std::string(BASE) + "[problem]\ngenerate.kind = se2\ncorner_cutting = 1\n", 33,
                "corner_cutting applies to 2D grid problems");
    expectError(std::string(BASE) + "[problem]\ngenerate.kind = se2\ngenerate.min_expansions = 5\n", 33,
                "min_expansions applies to rooms, corridors and clutter only");
    expectError(std::string(BASE) + "[problem]\ngenerate.kind = rooms\ngenerate.min_expansions = -1\n", 35,
                "generate.min_expansions");
    expectError(std::string(BASE) + "[problem]\ngenerate.kind = towers\n", 34, "known: grid2d");
    expectError(std::string("garbage\0data", 12), 1, "NUL byte");
    expectError("[benchmark]\ntime_limit=1\nmem_limit=1\nrun_count=1\n[planner]\nrrt=\n", 0, "no [problem] section");
    expectError(replaceLine(BASE, "[problem]\nname", "[problem]\ngenerate.kind = se2\nname"), 3, "takes no world");
    expectError(replaceLine(BASE, "[problem]\nname", "[problem]\ngenerate.kidn = se2\nname"), 4, "unknown key 'generate.kidn'");
}

TEST(BenchmarkConfig, ReadsFilesAndRejectsMissingOrHugeOnes)
{
    const auto dir = std::filesystem::temp_directory_path() / "avin_cfg_test";
    std::filesystem::create_directories(dir);
    const auto path = (dir / "bench.cfg").string();
    std::ofstream(path) << BASE;
    const auto cfg = readBenchmarkConfig(path, KNOWN);
    EXPECT_EQ(cfg.problems[0].world, (dir / "maps/depot.yaml").string());
    EXPECT_EQ(cfg.benchmark.output, (dir / "results/bench.log").string());
    EXPECT_THROW(readBenchmarkConfig((dir / "missing.cfg").string(), KNOWN), avin::InputError);
    EXPECT_THROW(readBenchmarkConfig(dir.string(), KNOWN), avin::InputError);  // a directory
}
