// FocalSearch against exact references: the cost bound w x optimal with adversarial, random and
// perfect focal heuristics on random 2D grids and SE(2) lattices, completeness, valid paths, the
// stop callback and the expansion budget.
#include <gtest/gtest.h>

#include <cmath>

#include "avin/grid/footprint.h"
#include "avin/grid/generators.h"
#include "avin/grid/random.h"
#include "avin/search/astar.h"
#include "avin/search/focal_bound.h"
#include "avin/search/focal_search.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

using namespace avin;
using namespace avin::search;

namespace
{
    /** Sum of the successor costs along @p path; -1 when two consecutive states are not successors. */
    template <class Env>
    double pathCost(const Env &env, const std::vector<int> &path)
    {
        double total = 0.0;
        for (std::size_t i = 1; i < path.size(); ++i)
        {
            double step = -1.0;
            env.forEachSuccessor(path[i - 1], [&](int next, double c) {
                if (next == path[i] && (step < 0 || c < step))
                    step = c;
            });
            if (step < 0)
                return -1.0;
            total += step;
        }
        return total;
    }

    /** The 20 x 20 random SE(2) world of @p seed (the se2World generator parameters, 0.2 m cells). */
    grid::OccupancyGrid se2World20(std::uint64_t seed)
    {
        auto g = grid::generateRandomRectangles(20, grid::RandomRectanglesParams::se2World(20), seed);
        g.setFrame(0.2, 0.0, 0.0);
        return g;
    }

    /** Two random lattice states; false when either pose is invalid (the caller skips the query). */
    bool randomQuery(const SE2LatticeEnvironment &env, grid::Rng &rng, int &s, int &t)
    {
        s = static_cast<int>(rng.uniformInt(0, env.numStates()));
        t = static_cast<int>(rng.uniformInt(0, env.numStates()));
        return env.poseValid(env.cellX(s), env.cellY(s), env.heading(s)) &&
               env.poseValid(env.cellX(t), env.cellY(t), env.heading(t));
    }

    /** A deterministic pseudo-random value per state (a "bad" learned heuristic). */
    double noise(int s)
    {
        std::uint64_t x = static_cast<std::uint64_t>(s) * 0x9E3779B97F4A7C15ULL;
        x ^= x >> 31;
        x *= 0xBF58476D1CE4E5B9ULL;
        x ^= x >> 29;
        return static_cast<double>(x % 1000) / 10.0;
    }
}  // namespace

TEST(FocalSearch, CostWithinBoundAndCompleteOnRandom2DGrids)
{
    int solvedQueries = 0, unreachable = 0;
    for (std::uint64_t seed = 1; seed <= 30; ++seed)
    {
        const auto g = grid::generateRandomRectangles(24, grid::RandomRectanglesParams::gridWorld(24), seed);
        const Grid2DEnvironment env(g);
        AStar<Grid2DEnvironment> astar(env);
        FocalSearch<Grid2DEnvironment> focal(env);
        grid::Rng rng(seed);
        for (int q = 0; q < 6; ++q)
        {
            const int sx = static_cast<int>(rng.uniformInt(0, 24)), sy = static_cast<int>(rng.uniformInt(0, 24));
            const int gx = static_cast<int>(rng.uniformInt(0, 24)), gy = static_cast<int>(rng.uniformInt(0, 24));
            if (g.occupied(sx, sy) || g.occupied(gx, gy))
                continue;
            const int start = env.stateId(sx, sy), goal = env.stateId(gx, gy);
            const OctileHeuristic2D h{&env, gx, gy};
            const auto optimal = astar.solve(start, goal, ZeroHeuristic{});
            const auto exact = costToGoField2D(env, gx, gy);
            for (const double w : {1.0, 1.2, 2.0, 5.0})
            {
                // adversarial (prefers states far from the goal), noise, and the perfect estimate
                const auto far = [&](int s) { return -exact[static_cast<std::size_t>(s)]; };
                const auto perfect = [&](int s) { return exact[static_cast<std::size_t>(s)]; };
                FocalOptions opt;
                opt.bound = w;
                const auto isGoal = [goal](int s) { return s == goal; };
                for (int kind = 0; kind < 3; ++kind)
                {
                    const auto r = kind == 0   ? focal.solve(start, isGoal, h, far, opt)
                                   : kind == 1 ? focal.solve(start, isGoal, h, noise, opt)
                                               : focal.solve(start, isGoal, h, perfect, opt);
                    ASSERT_EQ(r.found, optimal.found) << "seed " << seed << " w " << w << " kind " << kind;
                    if (!r.found)
                        continue;
                    EXPECT_LE(r.cost, w * optimal.cost + 1e-9) << "seed " << seed << " w " << w << " kind " << kind;
                    EXPECT_GE(r.cost, optimal.cost - 1e-9);
                    ASSERT_FALSE(r.path.empty());
                    EXPECT_EQ(r.path.front(), start);
                    EXPECT_EQ(r.path.back(), goal);
                    EXPECT_NEAR(pathCost(env, r.path), r.cost, 1e-9);
                    if (w == 1.0)
                    {
                        EXPECT_NEAR(r.cost, optimal.cost, 1e-9);
                    }
                }
            }
            optimal.found ? ++solvedQueries : ++unreachable;
        }
    }
    EXPECT_GT(solvedQueries, 100);
}

TEST(FocalSearch, PerfectFocalHeuristicGoesStraightToTheGoalWithinTheBound)
{
    // An open 40 x 40 grid: octile is exact, but A* breaks f ties among many states; focal search
    // with the exact cost-to-go and w > 1 expands just the path.
    const grid::OccupancyGrid g(40, 40);
    const Grid2DEnvironment env(g);
    FocalSearch<Grid2DEnvironment> focal(env);
    const int start = env.stateId(0, 0), goal = env.stateId(39, 20);
    const OctileHeuristic2D h{&env, 39, 20};
    const auto exact = costToGoField2D(env, 39, 20);
    FocalOptions opt;
    opt.bound = 1.1;
    const auto r = focal.solve(start, [goal](int s) { return s == goal; }, h,
                               [&](int s) { return exact[static_cast<std::size_t>(s)]; }, opt);
    ASSERT_TRUE(r.found);
    EXPECT_EQ(r.stats.expansions + 1, r.path.size());  // every expansion on the path
}

TEST(FocalSearch, CostWithinBoundOnSE2Lattice)
{
    const auto geom = std::make_shared<const SE2LatticeGeometry>(grid::Footprint::centauro(), 0.2);
    int solved = 0;
    for (std::uint64_t seed = 1; seed <= 8; ++seed)
    {
        const auto g = se2World20(seed);
        const SE2LatticeEnvironment env(g, geom);
        AStar<SE2LatticeEnvironment> astar(env);
        FocalSearch<SE2LatticeEnvironment> focal(env);
        grid::Rng rng(seed * 7);
        for (int q = 0; q < 24; ++q)
        {
            int s = 0, t = 0;
            if (!randomQuery(env, rng, s, t))
                continue;
            const SE2Heuristic h(env, env.cellX(t), env.cellY(t), env.heading(t), SE2Heuristic::Kind::Dijkstra2DTurn);
            const auto optimal = astar.solve(s, t, h);
            for (const double w : {1.0, 1.05, 1.5})
            {
                FocalOptions opt;
                opt.bound = w;
                const auto r = focal.solve(s, [t](int x) { return x == t; }, h, noise, opt);
                ASSERT_EQ(r.found, optimal.found);
                if (!r.found)
                    continue;
                EXPECT_LE(r.cost, w * optimal.cost + 1e-9);
                EXPECT_NEAR(pathCost(env, r.path), r.cost, 1e-9);
            }
            solved += optimal.found;
        }
    }
    EXPECT_GT(solved, 20);
}

TEST(FocalSearch, StopCallbackAndBudget)
{
    const grid::OccupancyGrid g(64, 64);
    const Grid2DEnvironment env(g);
    FocalSearch<Grid2DEnvironment> focal(env);
    const int goal = env.stateId(63, 63);
    int calls = 0;
    FocalOptions opt;
    opt.checkInterval = 10;
    opt.stop = [&] { return ++calls >= 3; };
    auto r = focal.solve(env.stateId(0, 0), [goal](int s) { return s == goal; }, ZeroHeuristic{}, noise, opt);
    EXPECT_TRUE(r.stopped);
    EXPECT_FALSE(r.found);
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(r.stats.expansions, 30u);
    FocalOptions budget;
    budget.maxExpansions = 5;
    r = focal.solve(env.stateId(0, 0), [goal](int s) { return s == goal; }, ZeroHeuristic{}, noise, budget);
    EXPECT_TRUE(r.exhausted);
    EXPECT_EQ(r.stats.expansions, 5u);
    // a walled-off goal: the search ends without a path (complete, not exhausted)
    const auto walled = grid::OccupancyGrid::fromAscii("..#..\n");
    const Grid2DEnvironment env2(walled);
    FocalSearch<Grid2DEnvironment> f2(env2);
    const int g2 = env2.stateId(4, 0);
    r = f2.solve(env2.stateId(0, 0), [g2](int s) { return s == g2; }, ZeroHeuristic{}, noise);
    EXPECT_FALSE(r.found);
    EXPECT_FALSE(r.exhausted);
    EXPECT_FALSE(r.stopped);
}

// focalExpansionBound: no focal search with bound w and this anchor expands fewer states, whatever
// its guide (noise, the anchor itself, a guide that prefers states far from the goal, and one that
// follows a known optimal path exactly); A* (w = 1) neither.
TEST(FocalSearch, ExpansionLowerBoundHoldsForEveryGuide)
{
    const auto geom = std::make_shared<const SE2LatticeGeometry>(grid::Footprint::centauro(), 0.2);
    int checked = 0, nontrivial = 0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed)
    {
        const auto g = se2World20(seed);
        const SE2LatticeEnvironment env(g, geom);
        AStar<SE2LatticeEnvironment> astar(env);
        FocalSearch<SE2LatticeEnvironment> focal(env);
        grid::Rng rng(seed * 13);
        for (int q = 0; q < 10; ++q)
        {
            int s = 0, t = 0;
            if (!randomQuery(env, rng, s, t))
                continue;
            const SE2Heuristic h(env, env.cellX(t), env.cellY(t), env.heading(t), SE2Heuristic::Kind::Dijkstra2DTurn);
            const auto isGoal = [t](int x) { return x == t; };
            for (const double w : {1.0, 1.05, 1.5})
            {
                const auto bound = focalExpansionBound(env, s, t, h, w);
                const auto optimal = astar.solve(s, t, h);
                ASSERT_EQ(bound.optimalCost == INFINITE_COST, !optimal.found);
                if (!optimal.found)
                    continue;
                EXPECT_NEAR(bound.optimalCost, optimal.cost, 1e-9);
                EXPECT_EQ(bound.optimalPathStates >= 1, true);
                EXPECT_LE(bound.fewestActions + 1, bound.optimalPathStates);
                if (w == 1.0)
                {
                    EXPECT_GE(optimal.stats.expansions, bound.mustExpand);
                }
                // a guide that knows one optimal path: 0 on it, large elsewhere
                std::vector<char> onPath(static_cast<std::size_t>(env.numStates()), 0);
                for (const int x : optimal.path)
                    onPath[static_cast<std::size_t>(x)] = 1;
                const auto oracle = [&](int x) { return onPath[static_cast<std::size_t>(x)] ? h(x) : 1e6 + h(x); };
                const auto far = [&](int x) { return -h(x); };
                FocalOptions opt;
                opt.bound = w;
                for (int kind = 0; kind < 4; ++kind)
                {
                    const auto r = kind == 0   ? focal.solve(s, isGoal, h, noise, opt)
                                   : kind == 1 ? focal.solve(s, isGoal, h, h, opt)
                                   : kind == 2 ? focal.solve(s, isGoal, h, far, opt)
                                               : focal.solve(s, isGoal, h, oracle, opt);
                    ASSERT_TRUE(r.found);
                    EXPECT_GE(r.stats.expansions, bound.mustExpand) << "seed " << seed << " w " << w << " guide " << kind;
                    EXPECT_GE(r.stats.expansions, bound.fewestActions) << "seed " << seed << " w " << w;
                    EXPECT_GE(r.path.size(), bound.fewestActions + 1);  // no path has fewer actions
                    EXPECT_GE(r.stats.expansions + 1, r.path.size());
                    ++checked;
                }
                nontrivial += bound.mustExpand > 1;
            }
        }
    }
    EXPECT_GT(checked, 60);
    EXPECT_GT(nontrivial, 4);  // the bound is not vacuous on these queries
}
