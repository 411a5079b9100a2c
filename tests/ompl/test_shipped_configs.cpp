// The shipped benchmark configs (benchmarks/configs/*.cfg, the README's main job among them) stay
// runnable: every file parses, every problem builds with a valid start and goal, every planner
// instance is configured with valid parameters, its model files exist, and its setup succeeds
// (a planner whose model or calibration does not load, or whose calibration belongs to another
// model file, returns CRASH from solve(); with an already-true termination condition nothing else
// is searched).
#include <gtest/gtest.h>

#include <filesystem>

#include <ompl/util/Console.h>

#include "avin/ompl/benchmark_config.h"
#include "avin/ompl/benchmark_runner.h"
#include "avin/ompl/planner_registry.h"

namespace ob = ompl::base;
using namespace avin::planning;

TEST(ShippedConfigs, EveryConfigParsesBuildsAndSetsUpItsPlanners)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    const std::filesystem::path dir = std::filesystem::path(AVIN_SOURCE_DIR) / "benchmarks" / "configs";
    int files = 0, instances = 0;
    for (const auto &entry : std::filesystem::directory_iterator(dir))
    {
        if (entry.path().extension() != ".cfg")
            continue;
        ++files;
        const std::string cfgPath = entry.path().string();
        SCOPED_TRACE(cfgPath);
        PlannerRegistry registry = PlannerRegistry::withDefaults();
        BenchmarkRunOptions options;
        options.pluginsFromEnvironment = false;
        const BenchmarkConfig cfg = loadBenchmarkConfig(cfgPath, registry, options);
        for (const auto &problem : cfg.problems)
        {
            const auto built = buildProblems(problem, cfgPath);
            ASSERT_FALSE(built.empty());
            const auto &first = built.front();  // one instance per [problem] section is enough here
            for (const auto &plc : cfg.planners)
            {
                for (const auto &kv : plc.params)
                    if (kv.first == "model" || kv.first == "calibration")
                        EXPECT_TRUE(std::filesystem::exists(kv.second.value)) << plc.key << "." << kv.first << " = " << kv.second.value;
                const auto si = first.setup->getSpaceInformation();
                auto planner = configurePlanner(registry, plc, si, cfgPath);
                planner->setProblemDefinition(first.setup->getProblemDefinition());
                planner->setup();
                const ob::PlannerStatus::StatusType status =
                    planner->solve(ob::PlannerTerminationCondition([] { return true; }));
                EXPECT_NE(status, ob::PlannerStatus::CRASH) << plc.key << " (" << planner->getName() << ") on " << first.name;
                first.setup->getProblemDefinition()->clearSolutionPaths();
                ++instances;
            }
        }
    }
    EXPECT_GE(files, 5);
    EXPECT_GT(instances, 20);
}
