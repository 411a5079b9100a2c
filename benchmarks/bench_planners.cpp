// OMPL layer: the time of one planner query through the Planner API, and what OMPL's benchmarking
// harness adds to it. ompl::tools::Benchmark runs every solve() with a termination condition that
// is evaluated by its own thread (Planner::solve(fn, 0.1)); that thread sleeps in 1 ms steps, so
// its join at the end of solve() adds up to 1 ms to every run's reported time.
//
//   build/benchmarks/bench_planners --benchmark_min_time=0.2
//
// Problems: 20 generated 32 x 32 SE(2) worlds (the paper's SE(2) protocol, seed 1: start and first
// goal of each), the same as a cfg's `generate.kind = se2`, `generate.size = 32`. Each benchmark
// iteration plans all 20 queries; the per-query time is the reported time / 20 (query_us, the mean)
// and median_query_us (each solve() timed on its own: clear and clearSolutionPaths are outside).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/util/Console.h>

#include "avin/data/dataset.h"
#include "avin/ompl/avin_guided_search.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/lattice_astar.h"

namespace
{
    namespace ob = ompl::base;
    using avin::planning::FootprintProblem;

    struct Query
    {
        std::shared_ptr<FootprintProblem> problem;
        ob::ProblemDefinitionPtr pdef;
        ob::PlannerPtr planner;
    };

    enum class Planner
    {
        LatticeAStar,
        FocalClassical,
        FocalAvin
    };

    std::vector<Query> makeQueries(Planner which, int size = 32, int count = 20)
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        avin::data::GenerateOptions go;
        go.kind = avin::data::DatasetKind::SE2;
        go.size = size;
        go.numEnvironments = count;
        go.tasksPerEnvironment = 1;
        go.seed = 1;
        go.threads = 1;
        const auto ds = avin::data::generateDataset(go);
        std::vector<Query> out;
        for (const auto &env : ds.environments)
        {
            Query q;
            q.problem = std::make_shared<FootprintProblem>(env.map, avin::grid::Footprint::centauro());
            const auto &si = q.problem->spaceInformation();
            q.pdef = std::make_shared<ob::ProblemDefinition>(si);
            const auto &t = env.tasks.front().goal;
            q.pdef->setStartAndGoalStates(q.problem->latticeState(env.start.x, env.start.y, env.start.h),
                                          q.problem->latticeState(t.x, t.y, t.h));
            if (which == Planner::LatticeAStar)
                q.planner = std::make_shared<avin::planning::LatticeAStar>(si);
            else
            {
                auto g = std::make_shared<avin::planning::AVINGuidedSearch>(si);
                if (which == Planner::FocalClassical)
                    g->setGuide("classical");
                else
                    g->setModel(std::string(AVIN_SOURCE_DIR) + "/models/avin2d_grid2d_32.pt");
                q.planner = g;
            }
            q.planner->setProblemDefinition(q.pdef);
            q.planner->setup();
            out.push_back(std::move(q));
        }
        return out;
    }

    // harness = false: a plain condition evaluated in the planner's thread (no extra thread);
    // harness = true: what ompl::tools::Benchmark does (Planner::solve(fn, 0.1): an evaluation thread).
    void runQueries(benchmark::State &state, Planner which, bool harness, int size = 32)
    {
        auto queries = makeQueries(which, size);
        std::size_t solved = 0, runs = 0;
        std::vector<double> seconds;
        for (auto _ : state)
            for (auto &q : queries)
            {
                const auto t0 = std::chrono::steady_clock::now();
                q.planner->clear();
                q.pdef->clearSolutionPaths();
                const auto end = ompl::time::now() + ompl::time::seconds(10.0);
                auto fn = [end] { return ompl::time::now() > end; };
                const ob::PlannerStatus status = harness ? q.planner->solve(fn, 0.1) : q.planner->solve(ob::PlannerTerminationCondition(fn));
                seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                solved += status == ob::PlannerStatus::EXACT_SOLUTION;
                ++runs;
            }
        if (!seconds.empty())
        {
            std::nth_element(seconds.begin(), seconds.begin() + static_cast<std::ptrdiff_t>(seconds.size() / 2), seconds.end());
            state.counters["median_query_us"] = 1e6 * seconds[seconds.size() / 2];
        }
        state.counters["solved_pct"] = runs > 0 ? 100.0 * static_cast<double>(solved) / static_cast<double>(runs) : 0.0;
        state.counters["query_us"] = benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(queries.size()),
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    }

    void BM_LatticeAStar_se2_32(benchmark::State &s) { runQueries(s, Planner::LatticeAStar, false); }
    void BM_LatticeAStar_se2_32_harnessPTC(benchmark::State &s) { runQueries(s, Planner::LatticeAStar, true); }
    void BM_FocalClassical_se2_32(benchmark::State &s) { runQueries(s, Planner::FocalClassical, false); }
    void BM_AVINGuided_se2_32(benchmark::State &s) { runQueries(s, Planner::FocalAvin, false); }

    // The harness's termination condition alone: thread start, first evaluation, join.
    void BM_HarnessPTC_only(benchmark::State &state)
    {
        for (auto _ : state)
        {
            const auto end = ompl::time::now() + ompl::time::seconds(10.0);
            ob::PlannerTerminationCondition ptc([end] { return ompl::time::now() > end; }, 0.1);
            benchmark::DoNotOptimize(ptc());
        }
    }
}  // namespace

BENCHMARK(BM_LatticeAStar_se2_32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LatticeAStar_se2_32_harnessPTC)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FocalClassical_se2_32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_AVINGuided_se2_32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HarnessPTC_only)->Unit(benchmark::kMicrosecond)->UseRealTime();

BENCHMARK_MAIN();
