// Contract details of the A* core found in review: budget vs "no path", blocked starts, tie-breaking,
// and the lattice's refusal of a map at the wrong resolution.
#include <gtest/gtest.h>

#include "avin/grid/error.h"
#include "avin/grid/generators.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

using namespace avin;
using namespace avin::search;

TEST(AStarContract, ExpansionBudgetIsReportedAsExhaustedNotAsNoPath)
{
    const auto g = grid::OccupancyGrid::fromAscii(".....\n");
    const Grid2DEnvironment env(g);
    AStar<Grid2DEnvironment> a(env);
    SearchOptions opt;
    opt.maxExpansions = 2;
    auto r = a.solve(env.stateId(0, 0), env.stateId(4, 0), ZeroHeuristic{}, opt);
    EXPECT_FALSE(r.found);
    EXPECT_TRUE(r.exhausted);
    EXPECT_EQ(r.stats.expansions, 2u);
    opt.maxExpansions = 4;  // (0..3 expanded, the goal popped)
    r = a.solve(env.stateId(0, 0), env.stateId(4, 0), ZeroHeuristic{}, opt);
    EXPECT_TRUE(r.found);
    EXPECT_FALSE(r.exhausted);
    const auto walled = grid::OccupancyGrid::fromAscii("..#..\n");
    const Grid2DEnvironment env2(walled);
    AStar<Grid2DEnvironment> b(env2);
    r = b.solve(env2.stateId(0, 0), env2.stateId(4, 0), ZeroHeuristic{});
    EXPECT_FALSE(r.found);
    EXPECT_FALSE(r.exhausted);
    EXPECT_FALSE(r.stopped);
}

TEST(AStarContract, StopCallbackEndsTheSearch)
{
    const grid::OccupancyGrid g(64, 64);
    const Grid2DEnvironment env(g);
    AStar<Grid2DEnvironment> a(env);
    int calls = 0;
    SearchOptions opt;
    opt.checkInterval = 10;
    opt.stop = [&]() { return ++calls >= 3; };
    const auto r = a.solve(env.stateId(0, 0), env.stateId(63, 63), ZeroHeuristic{}, opt);
    EXPECT_TRUE(r.stopped);
    EXPECT_FALSE(r.found);
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(r.stats.expansions, 30u);
}

TEST(AStarContract, BlockedStartCellHasNoMoves)
{
    const auto g = grid::OccupancyGrid::fromAscii("...\n.#.\n...\n");
    const Grid2DEnvironment env(g);
    AStar<Grid2DEnvironment> a(env);
    EXPECT_FALSE(a.solve(env.stateId(1, 1), env.stateId(0, 0), ZeroHeuristic{}).found);
}

TEST(AStarContract, EqualFTiesGoDeepSoAnExactHeuristicExpandsOnlyThePath)
{
    const auto g = grid::generateRandomRectangles(32, grid::RandomRectanglesParams::gridWorld(32), 1);
    const Grid2DEnvironment env(g, true);
    AStar<Grid2DEnvironment> a(env);
    for (int gx = 0; gx < 32; gx += 5)
        for (int gy = 0; gy < 32; gy += 7)
        {
            if (!env.isFree(gx, gy) || !env.isFree(16, 16))
                continue;
            const auto field = costToGoField2D(env, gx, gy);
            const auto r = a.solve(env.stateId(16, 16), env.stateId(gx, gy), [&](int s) { return field[s]; });
            if (!r.found)
                continue;
            EXPECT_EQ(r.stats.expansions + 1, r.path.size()) << "goal " << gx << "," << gy;
        }
}

TEST(AStarContract, LatticeRejectsAMapAtAnotherResolution)
{
    auto geom = std::make_shared<SE2LatticeGeometry>(grid::Footprint::centauro(), 0.2, 16);
    grid::OccupancyGrid fine(40, 40, 0.05);
    EXPECT_THROW(SE2LatticeEnvironment(fine, geom), InputError);
    grid::OccupancyGrid matching(40, 40, 0.2);
    EXPECT_NO_THROW(SE2LatticeEnvironment(matching, geom));
}
