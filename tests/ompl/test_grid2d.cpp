// The 2D grid world through OMPL: Grid2DProblem (validity, exact segment checks) and Grid2DAStar.
#include <gtest/gtest.h>

#include <cmath>

#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "avin/grid/generators.h"
#include "avin/grid/random.h"
#include "avin/ompl/grid2d_astar.h"
#include "avin/ompl/grid2d_problem.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"

using avin::planning::Grid2DAStar;
using avin::planning::Grid2DProblem;
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{
    const bool quietOmpl = []
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        return true;
    }();
}  // namespace

TEST(OmplGrid2DProblem, CornerRulesOfTheSegmentCheck)
{
    // Row 1 (top first): ".#" ; row 0: "#." -> the diagonal (0,1)-(1,0) cells are free, the others not.
    const auto g = avin::grid::OccupancyGrid::fromAscii(".#.\n#..\n...\n", 1.0);
    Grid2DProblem strict(g, 0.0, false), cutting(g, 0.0, true);
    // Diagonal from (0, 2) to (1, 1) passes the corner between occupied (1, 2) and (0, 1).
    const auto a = strict.cellState(0, 2), b = strict.cellState(1, 1);
    EXPECT_TRUE(strict.spaceInformation()->isValid(a.get()));
    EXPECT_TRUE(strict.spaceInformation()->isValid(b.get()));
    EXPECT_FALSE(strict.spaceInformation()->checkMotion(a.get(), b.get()));
    EXPECT_TRUE(cutting.spaceInformation()->checkMotion(a.get(), b.get()));
    // A straight move next to an obstacle is fine in both.
    const auto c = strict.cellState(2, 1);
    EXPECT_TRUE(strict.spaceInformation()->checkMotion(b.get(), c.get()));
    // Into an obstacle: invalid in both.
    const auto d = strict.cellState(1, 2);
    EXPECT_FALSE(strict.spaceInformation()->checkMotion(b.get(), d.get()));
    EXPECT_FALSE(cutting.spaceInformation()->checkMotion(b.get(), d.get()));
    // A long segment across an occupied cell's interior, and one passing beside it.
    EXPECT_FALSE(strict.motionValidator()->segmentFree(0.2, 0.5, 0.8, 2.5));
    EXPECT_FALSE(cutting.motionValidator()->segmentFree(0.2, 0.5, 0.8, 2.5));
    EXPECT_TRUE(strict.motionValidator()->segmentFree(0.5, 0.2, 2.5, 1.4));
    // Leaving the map is invalid.
    EXPECT_FALSE(strict.motionValidator()->segmentFree(2.5, 0.5, 3.5, 0.5));
}

TEST(OmplGrid2DProblem, SegmentCheckNeverMissesAnOccupiedCell)
{
    // Dense sampling along random segments finds no occupied cell on a segment declared free.
    avin::grid::Rng rng(3);
    const auto g = avin::grid::generateRandomRectangles(32, avin::grid::RandomRectanglesParams::gridWorld(32), 9);
    for (bool cut : {false, true})
    {
        Grid2DProblem p(g, 0.0, cut);
        std::size_t free = 0;
        for (int i = 0; i < 3000; ++i)
        {
            const double x0 = rng.uniform01() * 32, y0 = rng.uniform01() * 32;
            const double x1 = x0 + (rng.uniform01() - 0.5) * 8, y1 = y0 + (rng.uniform01() - 0.5) * 8;
            if (!p.motionValidator()->segmentFree(x0, y0, x1, y1))
                continue;
            ++free;
            for (int k = 0; k <= 400; ++k)
            {
                const double t = k / 400.0;
                const double x = x0 + t * (x1 - x0), y = y0 + t * (y1 - y0);
                ASSERT_FALSE(g.occupied(static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y))))
                    << "segment (" << x0 << "," << y0 << ")-(" << x1 << "," << y1 << ") corner cutting " << cut;
            }
        }
        EXPECT_GT(free, 300u);
    }
}

TEST(OmplGrid2DAStar, CostEqualsSearchAStar)
{
    avin::grid::Rng rng(17);
    for (bool cut : {false, true})
        for (std::uint64_t seed = 1; seed <= 6; ++seed)
        {
            auto map =
                avin::grid::generateRandomRectangles(32, avin::grid::RandomRectanglesParams::gridWorld(32), seed);
            map.setFrame(0.25, 1.0, -2.0);
            Grid2DProblem p(map, 0.0, cut);
            const avin::search::Grid2DEnvironment env(map, cut);
            avin::search::AStar<avin::search::Grid2DEnvironment> astar(env);
            for (int k = 0; k < 4; ++k)
            {
                int sx, sy, gx, gy;
                do
                {
                    sx = static_cast<int>(rng.uniformInt(0, 32));
                    sy = static_cast<int>(rng.uniformInt(0, 32));
                    gx = static_cast<int>(rng.uniformInt(0, 32));
                    gy = static_cast<int>(rng.uniformInt(0, 32));
                } while (!env.isFree(sx, sy) || !env.isFree(gx, gy));
                const auto r = astar.solve(env.stateId(sx, sy), env.stateId(gx, gy),
                                           avin::search::OctileHeuristic2D{&env, gx, gy});
                og::SimpleSetup ss(p.spaceInformation());
                ss.setStartAndGoalStates(p.cellState(sx, sy), p.cellState(gx, gy));
                auto planner = std::make_shared<Grid2DAStar>(ss.getSpaceInformation());
                ASSERT_TRUE(planner->params().setParam("corner_cutting", cut ? "1" : "0"));
                ss.setPlanner(planner);
                const auto status = ss.solve(5.0);
                if (!r.found)
                {
                    EXPECT_EQ(status, ob::PlannerStatus::APPROXIMATE_SOLUTION);
                    continue;
                }
                ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION);
                const auto &path = ss.getSolutionPath();
                EXPECT_NEAR(path.length(), r.cost * 0.25, 1e-9 * (1 + r.cost));
                EXPECT_EQ(planner->getExpansions(), r.stats.expansions);
                EXPECT_TRUE(path.check());
                for (std::size_t i = 1; i < path.getStateCount(); ++i)
                    ASSERT_TRUE(p.spaceInformation()->checkMotion(path.getState(i - 1), path.getState(i)));
            }
        }
}

TEST(OmplGrid2DAStar, OffCentreStartGoalAndBadInputs)
{
    const auto g = avin::grid::OccupancyGrid::fromAscii("....\n.##.\n....\n....\n", 0.5);
    Grid2DProblem p(g);
    auto run = [&](double x0, double y0, double x1, double y1, og::PathGeometric *out = nullptr)
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.state(x0, y0), p.state(x1, y1), 1e-15);
        ss.setPlanner(std::make_shared<Grid2DAStar>(ss.getSpaceInformation()));
        const auto status = ss.solve(1.0);
        if (out != nullptr && ss.haveSolutionPath())
            *out = ss.getSolutionPath();
        return status;
    };
    og::PathGeometric path(p.spaceInformation());
    ASSERT_EQ(run(0.1, 0.1, 1.9, 1.9, &path), ob::PlannerStatus::EXACT_SOLUTION);
    const auto *first = path.getState(0)->as<ob::RealVectorStateSpace::StateType>();
    const auto *last = path.getState(path.getStateCount() - 1)->as<ob::RealVectorStateSpace::StateType>();
    EXPECT_DOUBLE_EQ(first->values[0], 0.1);
    EXPECT_DOUBLE_EQ(last->values[1], 1.9);
    EXPECT_TRUE(path.check());
    EXPECT_EQ(run(0.75, 1.25, 1.9, 1.9), ob::PlannerStatus::INVALID_START);  // occupied cell (1, 2)
    EXPECT_EQ(run(0.1, 0.1, 1.25, 1.25), ob::PlannerStatus::INVALID_GOAL);   // occupied cell (2, 2)
    EXPECT_EQ(run(-1.0, 0.1, 1.9, 1.9), ob::PlannerStatus::INVALID_START);   // outside
    EXPECT_EQ(run(0.1, 0.1, 1.9, 2.5), ob::PlannerStatus::INVALID_GOAL);     // outside

    Grid2DAStar planner(p.spaceInformation());
    EXPECT_TRUE(planner.params().setParam("corner_cutting", "1"));
    EXPECT_TRUE(planner.getCornerCutting());
    EXPECT_FALSE(planner.params().setParam("weight", "0.9"));
    EXPECT_TRUE(planner.params().setParam("weight", "3"));
    EXPECT_DOUBLE_EQ(planner.getWeight(), 3.0);
}
