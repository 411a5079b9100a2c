// Dataset aggregation (avin dagger): the added tasks start at poses the model's own rollouts reached
// (where failed rollouts ended first), keep their map and goal, and carry the expert's optimal path,
// checked against a brute-force shortest-path relaxation over the rollout's own motion rule.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <tuple>

#include "avin/data/dataset.h"
#include "avin/data/rollout.h"
#include "avin/grid/error.h"
#include "avin/learning/dagger.h"
#include "avin/learning/evaluator.h"
#include "avin/learning/model.h"

using namespace avin;
using namespace avin::learning;

namespace
{
    data::Dataset tinyDataset(data::DatasetKind kind, int environments, std::uint64_t seed)
    {
        data::GenerateOptions g;
        g.kind = kind;
        g.size = 16;
        g.numEnvironments = environments;
        g.tasksPerEnvironment = 3;
        g.threads = 1;
        g.seed = seed;
        return data::generateDataset(g);
    }

    /** Shortest cost from @p from to @p to by relaxing every valid action of every pose until nothing
     *  changes (Bellman-Ford): no search code of the library, only its motion rule and action costs. */
    double bruteForceCost(const data::Dataset &ds, const grid::OccupancyGrid &map, const data::RolloutOptions &ro,
                          const data::Pose &from, const data::Pose &to)
    {
        const bool se2 = ds.kind == data::DatasetKind::SE2;
        const int H = se2 ? ds.numHeadings : 1, A = se2 ? 10 : 8, S = ds.size;
        auto id = [&](const data::Pose &p) { return (p.y * S + p.x) * H + p.h; };
        std::vector<double> d(static_cast<std::size_t>(S * S * H), std::numeric_limits<double>::infinity());
        d[static_cast<std::size_t>(id(from))] = 0;
        for (bool changed = true; changed;)
        {
            changed = false;
            for (int y = 0; y < S; ++y)
                for (int x = 0; x < S; ++x)
                    for (int h = 0; h < H; ++h)
                    {
                        const data::Pose p{x, y, h};
                        const double dp = d[static_cast<std::size_t>(id(p))];
                        if (!std::isfinite(dp))
                            continue;
                        for (int a = 0; a < A; ++a)
                        {
                            if (!data::actionValid(map, p, a, ro))
                                continue;
                            const auto q = data::applyAction(p, a, se2, H);
                            const double c = dp + data::pathCost({p, q}, ds.kind, H, ro.turnCost);
                            auto &dq = d[static_cast<std::size_t>(id(q))];
                            if (c < dq - 1e-9)
                            {
                                dq = c;
                                changed = true;
                            }
                        }
                    }
        }
        return d[static_cast<std::size_t>(id(to))];
    }

    /** Every property of aggregateExpertStates' output against the model's own rollouts. */
    void checkAggregation(const Model &model, const data::Dataset &ds, int statesPerTask)
    {
        DaggerOptions o;
        o.statesPerTask = statesPerTask;
        o.maxBatch = 5;  // several lockstep batches
        DaggerSummary s;
        const auto out = aggregateExpertStates(model, ds, o, &s);

        // The same rollouts, independently.
        const auto tasks = rolloutTasks(ds);
        MapLattices lattices;
        const auto ro = datasetRolloutOptions(ds, tasks, model.config().mapSize, lattices, "test");
        const auto results = data::rollout(tasks, model.policy(), ro);
        std::size_t failed = 0, suboptimal = 0;
        // The failed and suboptimal rollouts by environment, and where each failed one ended.
        std::multimap<std::size_t, std::size_t> byEnv;  // environment -> rollout index
        std::vector<std::pair<std::size_t, data::Pose>> failedEnds;
        std::size_t i = 0;
        for (std::size_t e = 0; e < ds.environments.size(); ++e)
            for (std::size_t k = 0; k < ds.environments[e].tasks.size(); ++k, ++i)
            {
                const auto &r = results[i];
                if (!r.success())
                {
                    ++failed;
                    failedEnds.emplace_back(i, r.path.back());
                }
                else if (r.cost > tasks[i].optimalCost + 1e-6)
                    ++suboptimal;
                else
                    continue;
                byEnv.emplace(e, i);
            }
        ASSERT_GT(failed, 0u) << "the untrained model must fail somewhere for this test to mean anything";
        EXPECT_EQ(s.rollouts, tasks.size());
        EXPECT_EQ(s.failed, failed);
        EXPECT_EQ(s.suboptimal, suboptimal);
        EXPECT_EQ(s.unreachable, 0u);
        EXPECT_EQ(out.environments.size(), ds.environments.size() + s.statesAdded);
        EXPECT_LE(s.statesAdded, static_cast<std::size_t>(statesPerTask) * (failed + suboptimal));
        EXPECT_GE(s.statesAdded, failed);  // at least every failed rollout's end

        // The input first, unchanged; then the new single-task environments.
        for (std::size_t e = 0; e < ds.environments.size(); ++e)
        {
            EXPECT_EQ(out.environments[e].start, ds.environments[e].start);
            EXPECT_EQ(out.environments[e].tasks.size(), ds.environments[e].tasks.size());
        }
        std::vector<bool> endFound(failedEnds.size(), false);
        MapLattices outLattices;
        const auto outTasks = rolloutTasks(out);
        const auto outRules = datasetRolloutOptions(out, outTasks, model.config().mapSize, outLattices, "test");
        for (std::size_t e = ds.environments.size(); e < out.environments.size(); ++e)
        {
            const auto &added = out.environments[e];
            ASSERT_EQ(added.tasks.size(), 1u);
            const auto &t = added.tasks[0];
            // Its start lies on a failed or suboptimal rollout of the same goal on the same map.
            bool fromRollout = false;
            for (std::size_t src = 0; src < ds.environments.size() && !fromRollout; ++src)
            {
                if (!(ds.environments[src].map == added.map))
                    continue;
                const auto range = byEnv.equal_range(src);
                for (auto it = range.first; it != range.second; ++it)
                {
                    const auto &r = results[it->second];
                    if (tasks[it->second].goal != t.goal ||
                        std::find(r.path.begin(), r.path.end(), added.start) == r.path.end())
                        continue;
                    fromRollout = true;
                    for (std::size_t f = 0; f < failedEnds.size(); ++f)
                        if (failedEnds[f].first == it->second && failedEnds[f].second == added.start)
                            endFound[f] = true;
                }
            }
            EXPECT_TRUE(fromRollout) << "added environment " << e;
            // The expert's path: from the start to the goal, every step a valid motion, optimal.
            ASSERT_GE(t.path.size(), 2u);
            EXPECT_EQ(t.path.front(), added.start);
            EXPECT_EQ(t.path.back(), t.goal);
            const auto actions = data::pathActions(t.path, out.kind, out.numHeadings);
            for (std::size_t j = 0; j < actions.size(); ++j)
                EXPECT_TRUE(data::actionValid(added.map, t.path[j], actions[j], outRules)) << "environment " << e;
            EXPECT_NEAR(t.cost, data::pathCost(t.path, out.kind, out.numHeadings, outRules.turnCost), 1e-9);
            EXPECT_NEAR(t.cost, bruteForceCost(out, added.map, outRules, added.start, t.goal), 1e-9)
                << "environment " << e;
        }
        for (std::size_t f = 0; f < failedEnds.size(); ++f)
            EXPECT_TRUE(endFound[f]) << "the end of failed rollout " << failedEnds[f].first << " was not added";

        // Deterministic for a seed; a written file loads back whole.
        EXPECT_EQ(aggregateExpertStates(model, ds, o).environments.size(), out.environments.size());
        const auto file = (std::filesystem::temp_directory_path() / "avin_dagger_test.avds").string();
        data::saveDataset(out, file);
        const auto back = data::loadDataset(file);
        EXPECT_EQ(back.environments.size(), out.environments.size());
        EXPECT_EQ(back.numTasks(), out.numTasks());
    }
}  // namespace

TEST(Dagger, TwoDAddedTasksStartWhereRolloutsWentAndCarryOptimalExpertPaths)
{
    const auto ds = tinyDataset(data::DatasetKind::Grid2D, 8, 21);
    const Model m = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::HVIN, 16), 4);
    checkAggregation(m, ds, 1);
    checkAggregation(m, ds, 3);
}

TEST(Dagger, SE2AddedTasksStartWhereRolloutsWentAndCarryOptimalExpertPaths)
{
    const auto ds = tinyDataset(data::DatasetKind::SE2, 4, 22);
    const Model m = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::AVINSE2, 16), 4);
    checkAggregation(m, ds, 2);
}

TEST(Dagger, OnlyNewAndBadOptions)
{
    const auto ds = tinyDataset(data::DatasetKind::Grid2D, 4, 23);
    const Model m = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::HVIN, 16), 4);
    DaggerOptions o;
    o.keepOriginal = false;
    DaggerSummary s;
    const auto onlyNew = aggregateExpertStates(m, ds, o, &s);
    EXPECT_EQ(onlyNew.environments.size(), s.statesAdded);
    EXPECT_EQ(onlyNew.kind, ds.kind);
    EXPECT_EQ(onlyNew.cornerCutting, ds.cornerCutting);
    for (auto bad : {std::make_tuple(0, 0, 1), std::make_tuple(1, -1, 1), std::make_tuple(1, 0, 0)})
    {
        DaggerOptions b;
        std::tie(b.statesPerTask, b.maxEnvironments, b.threads) = bad;
        EXPECT_THROW(aggregateExpertStates(m, ds, b), InputError);
    }
    // A dataset that does not fit the network.
    const Model se2 = Model::create(NetworkConfig::defaults(NetworkConfig::Arch::AVINSE2, 16), 4);
    EXPECT_THROW(aggregateExpertStates(se2, ds, DaggerOptions{}), InputError);
}
