// LatticeAStar through OMPL: optimality vs the search layer, path validity under FCL, termination,
// bad inputs, exceptions, parameters, planner data and Benchmark columns.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include "avin/grid/generators.h"
#include "avin/grid/random.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/lattice_astar.h"
#include "avin/search/astar.h"
#include "lattice_poses.h"
#include "throwing_checker.h"

using avin::planning::FootprintProblem;
using avin::planning::LatticeAStar;
using avin::planning::LatticePose;
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace
{
    // OMPL informs on every solve; keep the test log readable.
    const bool quietOmpl = []
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        return true;
    }();

    avin::grid::OccupancyGrid randomSe2Map(std::uint64_t seed)
    {
        auto g = avin::grid::generateRandomRectangles(32, avin::grid::RandomRectanglesParams::se2World(32), seed);
        g.setFrame(0.2, -1.3, 2.7);
        return g;
    }

    struct Query
    {
        LatticePose start, goal;
        double cost;  // cells, direct search::AStar
        std::size_t expansions;
    };

    /** A random solvable lattice query, its optimal cost from search::AStar directly. */
    Query randomQuery(const FootprintProblem &p, avin::grid::Rng &rng,
                      avin::search::SE2Heuristic::Kind kind = avin::search::SE2Heuristic::Kind::Dijkstra2DTurn)
    {
        const auto &env = *p.world()->lattice;
        auto pick = [&] { return avin_test::randomValidPose(env, rng); };
        for (;;)
        {
            const LatticePose s = pick(), g = pick();
            if (std::abs(s.ix - g.ix) + std::abs(s.iy - g.iy) < 10)
                continue;
            avin::search::AStar<avin::search::SE2LatticeEnvironment> astar(env);
            const avin::search::SE2Heuristic h(env, g.ix, g.iy, g.heading, kind);
            const auto r = astar.solve(env.stateId(s.ix, s.iy, s.heading), env.stateId(g.ix, g.iy, g.heading), h);
            if (r.found)
                return Query{s, g, r.cost, r.stats.expansions};
        }
    }

    /** Every state valid and every segment valid under the problem's FCL checker and motion validator. */
    void expectPathValid(const ob::SpaceInformationPtr &si, const og::PathGeometric &path)
    {
        ASSERT_GE(path.getStateCount(), 1u);
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
            ASSERT_TRUE(si->isValid(path.getState(i))) << "state " << i;
        for (std::size_t i = 1; i < path.getStateCount(); ++i)
            ASSERT_TRUE(si->checkMotion(path.getState(i - 1), path.getState(i))) << "segment " << i;
        EXPECT_TRUE(path.check());
    }

}  // namespace

TEST(OmplLatticeAStar, CostEqualsSearchAStarAndPathsPassFcl)
{
    avin::grid::Rng rng(2024);
    for (std::uint64_t seed = 1; seed <= 8; ++seed)
    {
        FootprintProblem p(randomSe2Map(seed), avin::grid::Footprint::centauro());
        const double res = p.frame().resolution();
        for (int k = 0; k < 3; ++k)
        {
            const Query q = randomQuery(p, rng);
            og::SimpleSetup ss(p.spaceInformation());
            ss.setStartAndGoalStates(p.latticeState(q.start.ix, q.start.iy, q.start.heading),
                                     p.latticeState(q.goal.ix, q.goal.iy, q.goal.heading));
            auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
            ss.setPlanner(planner);
            const auto status = ss.solve(10.0);
            ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << "seed " << seed;
            const auto &path = ss.getSolutionPath();
            EXPECT_NEAR(path.length(), q.cost * res, 1e-9 * q.cost) << "seed " << seed << " query " << k;
            EXPECT_NEAR(planner->getLatticeCost(), q.cost * res, 1e-9 * q.cost);
            EXPECT_EQ(planner->getExpansions(), q.expansions);
            EXPECT_EQ(planner->getLatticePath().front(), q.start);
            EXPECT_EQ(planner->getLatticePath().back(), q.goal);
            EXPECT_EQ(path.getStateCount(), planner->getLatticePath().size());
            expectPathValid(p.spaceInformation(), path);
            // The path starts and ends at exactly the given states.
            EXPECT_TRUE(
                p.spaceInformation()->equalStates(path.getState(0), ss.getProblemDefinition()->getStartState(0)));
            EXPECT_TRUE(ss.getGoal()->isSatisfied(path.getState(path.getStateCount() - 1)));
        }
    }
}

TEST(OmplLatticeAStar, AllHeuristicsGiveTheOptimalCost)
{
    avin::grid::Rng rng(77);
    FootprintProblem p(randomSe2Map(3), avin::grid::Footprint::centauro());
    const Query q = randomQuery(p, rng);
    std::size_t prevExpansions = std::numeric_limits<std::size_t>::max();
    for (const char *h : {"zero", "octile", "octile_turn", "dijkstra2d", "dijkstra2d_turn"})
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.latticeState(q.start.ix, q.start.iy, q.start.heading),
                                 p.latticeState(q.goal.ix, q.goal.iy, q.goal.heading));
        auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
        ASSERT_TRUE(planner->params().setParam("heuristic", h));
        ss.setPlanner(planner);
        ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION) << h;
        EXPECT_NEAR(ss.getSolutionPath().length(), q.cost * 0.2, 1e-9 * q.cost) << h;
        if (std::string(h) == "dijkstra2d_turn")
        {
            EXPECT_LE(planner->getExpansions(), prevExpansions);  // the strongest: fewest expansions
        }
        prevExpansions = planner->getExpansions();
    }
}

TEST(OmplLatticeAStar, WeightedSearchIsBoundedSuboptimal)
{
    avin::grid::Rng rng(5);
    FootprintProblem p(randomSe2Map(4), avin::grid::Footprint::centauro());
    for (int k = 0; k < 3; ++k)
    {
        const Query q = randomQuery(p, rng);
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.latticeState(q.start.ix, q.start.iy, q.start.heading),
                                 p.latticeState(q.goal.ix, q.goal.iy, q.goal.heading));
        auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
        ASSERT_TRUE(planner->params().setParam("weight", "2.0"));
        ss.setPlanner(planner);
        ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
        EXPECT_GE(ss.getSolutionPath().length(), q.cost * 0.2 * (1 - 1e-9));
        EXPECT_LE(ss.getSolutionPath().length(), 2.0 * q.cost * 0.2 * (1 + 1e-9));
        expectPathValid(p.spaceInformation(), ss.getSolutionPath());
    }
}

TEST(OmplLatticeAStar, OffLatticeStartAndGoalAreJoinedExactly)
{
    avin::grid::Rng rng(31);
    const auto &fp = avin::grid::Footprint::centauro();
    int solved = 0;
    for (std::uint64_t seed = 10; seed < 16; ++seed)
    {
        FootprintProblem p(randomSe2Map(seed), fp);
        const auto &f = p.frame();
        auto randomValidState = [&]
        {
            for (;;)
            {
                auto s =
                    p.state(f.minX() + rng.uniform01() * (f.maxX() - f.minX()),
                            f.minY() + rng.uniform01() * (f.maxY() - f.minY()), -M_PI + 2 * M_PI * rng.uniform01());
                if (p.spaceInformation()->isValid(s.get()))
                    return s;
            }
        };
        const auto s = randomValidState(), g = randomValidState();
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(s, g, 1e-15);  // ompl_benchmark-style tiny threshold
        auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
        ss.setPlanner(planner);
        const auto status = ss.solve(10.0);
        if (status != ob::PlannerStatus::EXACT_SOLUTION)
            continue;  // the lattice may not connect these random poses
        ++solved;
        const auto &path = ss.getSolutionPath();
        expectPathValid(p.spaceInformation(), path);
        EXPECT_TRUE(p.spaceInformation()->equalStates(path.getState(0), s.get()));
        EXPECT_TRUE(p.spaceInformation()->equalStates(path.getState(path.getStateCount() - 1), g.get()));
        // Length = connecting motions + lattice cost.
        const std::size_t n = path.getStateCount();
        const double connect = p.spaceInformation()->distance(path.getState(0), path.getState(1)) +
                               p.spaceInformation()->distance(path.getState(n - 2), path.getState(n - 1));
        EXPECT_NEAR(path.length(), planner->getLatticeCost() + connect, 1e-9);
    }
    EXPECT_GE(solved, 3);
}

TEST(OmplLatticeAStar, RRTConnectIsNoShorterThanTheLatticeOptimum)
{
    avin::grid::Rng rng(8);
    FootprintProblem p(randomSe2Map(2), avin::grid::Footprint::centauro());
    const Query q = randomQuery(p, rng);
    const double lattice = q.cost * 0.2;
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(q.start.ix, q.start.iy, q.start.heading),
                             p.latticeState(q.goal.ix, q.goal.iy, q.goal.heading));
    ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
    ASSERT_EQ(ss.solve(30.0), ob::PlannerStatus::EXACT_SOLUTION);
    ss.simplifySolution(0.5);
    const auto &path = ss.getSolutionPath();
    expectPathValid(p.spaceInformation(), path);
    // A continuous path can beat the 8-connected lattice by at most the octile/Euclid ratio on each
    // straight stretch (turns cost the same in both): sqrt(4 - 2 sqrt 2) = 1.0824.
    const double bound = lattice / std::sqrt(4.0 - 2.0 * std::sqrt(2.0));
    std::printf("[ RRTConnect ] simplified length %.3f m, lattice optimum %.3f m (bound %.3f m)\n", path.length(),
                lattice, bound);
    EXPECT_GE(path.length(), bound - 1e-6);
}

TEST(OmplLatticeAStar, TerminationConditionStopsTheSearch)
{
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(3, 3, 0), p.latticeState(28, 28, 8));
    auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
    ASSERT_TRUE(planner->params().setParam("heuristic", "zero"));  // Dijkstra: many expansions
    ss.setPlanner(planner);
    ss.setup();
    int checks = 0;
    const ob::PlannerTerminationCondition ptc([&checks] { return ++checks > 4; });
    const auto status = ss.solve(ptc);
    EXPECT_TRUE(status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
        << status.asString();
    // Polled before the search and then every 256 expansions.
    EXPECT_GE(planner->getExpansions(), 3u * 256u);
    EXPECT_LE(planner->getExpansions(), 5u * 256u);
    if (status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
    {
        EXPECT_TRUE(ss.haveSolutionPath());
        EXPECT_FALSE(ss.haveExactSolutionPath());
        expectPathValid(p.spaceInformation(), ss.getSolutionPath());
    }
    // An already-true condition: nothing is searched.
    planner->clear();
    ss.getProblemDefinition()->clearSolutionPaths();
    EXPECT_EQ(ss.solve(ob::PlannerTerminationCondition([] { return true; })), ob::PlannerStatus::TIMEOUT);
}

TEST(OmplLatticeAStar, TheHeuristicFieldStopsWithTheTerminationCondition)
{
    // A 600 x 600 map split by a wall with one gap at the far end. The lazy dijkstra2d_turn field
    // grows from the goal (above the wall) towards the start (below it): before it can give the
    // start's value it floods most of the upper half, polling the condition every 65,536 cells. A
    // condition that fires at its second poll there stops the query: TIMEOUT, no path.
    avin::grid::OccupancyGrid g(600, 600, 0.2);
    for (int x = 0; x < 560; ++x)
        for (int y = 300; y < 303; ++y)
            g.set(x, y, true);
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(10, 200, 0), p.latticeState(10, 590, 8));
    auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
    ss.setPlanner(planner);
    ss.setup();
    int checks = 0;
    const auto status = ss.solve(ob::PlannerTerminationCondition([&checks] { return ++checks > 2; }));
    EXPECT_EQ(status, ob::PlannerStatus::TIMEOUT) << status.asString();
    EXPECT_EQ(planner->getExpansions(), 0u);
    // One poll before the search, one in the field that returns false, one that stops it, and at
    // most one of the lattice search's own (every 256 expansions) before it sees the stop.
    EXPECT_GE(checks, 3);
    EXPECT_LE(checks, 4);
    EXPECT_FALSE(ss.haveSolutionPath());
    // With time, the same query is solved; the field then stopped early on its own: the lazy search
    // closed fewer cells than the map has.
    planner->clear();
    EXPECT_EQ(ss.solve(60.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_GT(planner->getFieldCells(), 2u * 65536u);
    EXPECT_LT(planner->getFieldCells(), 600u * 600u);
}

TEST(OmplLatticeAStar, ApproximateWhenTheGoalIsUnreachable)
{
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    for (int iy = 0; iy < 32; ++iy)
        g.set(16, iy, true);  // a wall: the two halves are disconnected
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(5, 16, 0), p.latticeState(26, 16, 0));
    auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
    ss.setPlanner(planner);
    EXPECT_EQ(ss.solve(10.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
    ASSERT_TRUE(ss.haveSolutionPath());
    EXPECT_FALSE(ss.haveExactSolutionPath());
    const auto &path = ss.getSolutionPath();
    expectPathValid(p.spaceInformation(), path);
    // It ends next to the wall: the wheels of x = 13 (base cell) are at cells 11 and 15.
    const auto *last = path.getState(path.getStateCount() - 1)->as<ob::SE2StateSpace::StateType>();
    EXPECT_NEAR(last->getX(), -0.0 + (13 + 0.5) * 0.2, 1e-9);
    EXPECT_GT(ss.getProblemDefinition()->getSolutionDifference(), 0.0);
}

TEST(OmplLatticeAStar, InvalidStartAndGoal)
{
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    g.set(10, 12, true);
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    auto run = [&](const ob::ScopedState<ob::SE2StateSpace> &s, const ob::ScopedState<ob::SE2StateSpace> &t)
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(s, t);
        ss.setPlanner(std::make_shared<LatticeAStar>(ss.getSpaceInformation()));
        return ss.solve(5.0);
    };
    const auto good = p.latticeState(20, 20, 0), good2 = p.latticeState(25, 20, 4);
    const auto blocked = p.latticeState(8, 10, 0);  // wheel (+0.4, +0.4) on cell (10, 12)
    ASSERT_FALSE(p.spaceInformation()->isValid(blocked.get()));
    EXPECT_EQ(run(blocked, good), ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(run(good, blocked), ob::PlannerStatus::INVALID_GOAL);
    EXPECT_EQ(run(p.state(-5.0, 3.0, 0.0), good), ob::PlannerStatus::INVALID_START);  // outside the bounds
    EXPECT_EQ(run(good, p.state(0.3, 3.0, 0.0)), ob::PlannerStatus::INVALID_GOAL);    // wheels off the map
    EXPECT_EQ(run(good, good2), ob::PlannerStatus::EXACT_SOLUTION);
}

TEST(OmplLatticeAStar, ExceptionsBecomeCrash)
{
    FootprintProblem p(avin::grid::OccupancyGrid(32, 32, 0.2), avin::grid::Footprint::centauro());
    for (int after : {0, 5})
    {
        // A SpaceInformation whose validity checker throws (after a few calls); the world is given.
        auto si = std::make_shared<ob::SpaceInformation>(p.stateSpace());
        si->setStateValidityChecker(std::make_shared<avin_test::ThrowingChecker>(si, after));
        si->setup();
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        // Off the lattice: joining the start to the lattice calls the checker a few more times.
        pdef->setStartAndGoalStates(p.state(1.05, 1.07, 0.1), p.latticeState(20, 20, 0));
        auto planner = std::make_shared<LatticeAStar>(si, p.world());
        planner->setProblemDefinition(pdef);
        planner->setup();
        EXPECT_EQ(planner->solve(5.0), ob::PlannerStatus::CRASH) << "after " << after;
    }
    // No world at all: CRASH from solve(), nothing thrown.
    auto si = std::make_shared<ob::SpaceInformation>(p.stateSpace());
    si->setStateValidityChecker([](const ob::State *) { return true; });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(p.latticeState(5, 5, 0), p.latticeState(20, 20, 0));
    auto planner = std::make_shared<LatticeAStar>(si);
    planner->setProblemDefinition(pdef);
    EXPECT_NO_THROW(planner->setup());
    EXPECT_EQ(planner->solve(1.0), ob::PlannerStatus::CRASH);
    // No problem definition: checkValidity() throws inside solve(): CRASH.
    auto bare = std::make_shared<LatticeAStar>(p.spaceInformation());
    EXPECT_EQ(bare->solve(1.0), ob::PlannerStatus::CRASH);
}

TEST(OmplLatticeAStar, ClearThenSolveGivesTheSameResult)
{
    avin::grid::Rng rng(11);
    FootprintProblem p(randomSe2Map(6), avin::grid::Footprint::centauro());
    const Query q = randomQuery(p, rng);
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(q.start.ix, q.start.iy, q.start.heading),
                             p.latticeState(q.goal.ix, q.goal.iy, q.goal.heading));
    auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
    ss.setPlanner(planner);
    ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
    const og::PathGeometric first = ss.getSolutionPath();
    const std::size_t expansions = planner->getExpansions();
    const auto lattice = planner->getLatticePath();
    ss.clear();  // planner->clear() + pdef solutions
    EXPECT_EQ(planner->getExpansions(), 0u);
    EXPECT_TRUE(planner->getLatticePath().empty());
    ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
    const auto &second = ss.getSolutionPath();
    EXPECT_EQ(planner->getExpansions(), expansions);
    EXPECT_EQ(planner->getLatticePath(), lattice);
    ASSERT_EQ(second.getStateCount(), first.getStateCount());
    for (std::size_t i = 0; i < first.getStateCount(); ++i)
        EXPECT_TRUE(p.spaceInformation()->equalStates(first.getState(i), second.getState(i)));
    // And a repeated solve() without clear() also gives the same answer.
    ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner->getExpansions(), expansions);
}

TEST(OmplLatticeAStar, ParametersByName)
{
    FootprintProblem p(avin::grid::OccupancyGrid(16, 16, 0.2), avin::grid::Footprint::centauro());
    LatticeAStar planner(p.spaceInformation());
    auto &params = planner.params();
    std::string v;
    ASSERT_TRUE(params.getParam("heuristic", v));
    EXPECT_EQ(v, "dijkstra2d_turn");
    EXPECT_TRUE(params.setParam("heuristic", "octile"));
    EXPECT_EQ(planner.getHeuristic(), "octile");
    EXPECT_FALSE(params.setParam("heuristic", "euclidean"));  // unknown value: rejected, old value kept
    EXPECT_EQ(planner.getHeuristic(), "octile");
    EXPECT_TRUE(params.setParam("weight", "1.5"));
    EXPECT_DOUBLE_EQ(planner.getWeight(), 1.5);
    EXPECT_FALSE(params.setParam("weight", "0.5"));
    // (A non-number like "abc" or "nan" makes OMPL 1.5.2's SpecificParam<double> throw out of setParam: OMPL's
    // behaviour, not ours; a cfg runner must catch it.)
    EXPECT_THROW(planner.setWeight(std::nan("")), std::invalid_argument);
    EXPECT_THROW(planner.setHeuristic("euclidean"), std::invalid_argument);
    EXPECT_DOUBLE_EQ(planner.getWeight(), 1.5);
    EXPECT_FALSE(params.setParam("no_such_param", "1"));
    EXPECT_EQ(params.getParam("heuristic")->getRangeSuggestion(), "zero,octile,octile_turn,dijkstra2d,dijkstra2d_turn,footprint2d,footprint2d_turn");
    EXPECT_TRUE(params.setParams({{"heuristic", "dijkstra2d"}, {"weight", "1"}}));
    EXPECT_EQ(planner.getHeuristic(), "dijkstra2d");
    EXPECT_TRUE(params.setParam("heuristic", "footprint2d_turn"));
    EXPECT_EQ(planner.getHeuristic(), "footprint2d_turn");
}

TEST(OmplLatticeAStar, GoalRegionWithSampleableStates)
{
    FootprintProblem p(avin::grid::OccupancyGrid(32, 32, 0.2), avin::grid::Footprint::centauro());
    const auto &si = p.spaceInformation();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->addStartState(p.latticeState(5, 5, 0));
    auto goals = std::make_shared<ob::GoalStates>(si);
    goals->addState(p.state(0.1, 0.1, 0.0));  // invalid: wheels off the map; skipped
    goals->addState(p.state(4.05, 3.93, 0.3));
    pdef->setGoal(goals);
    auto planner = std::make_shared<LatticeAStar>(si);
    planner->setProblemDefinition(pdef);
    EXPECT_EQ(planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
    const auto path = pdef->getSolutionPath()->as<og::PathGeometric>();
    EXPECT_TRUE(si->equalStates(path->getState(path->getStateCount() - 1), goals->getState(1)));
}

TEST(OmplLatticeAStar, GoalRegionWithoutSamplesIsUnrecognized)
{
    // A goal region that cannot give a state to plan to.
    class DiskGoal : public ob::GoalRegion
    {
    public:
        explicit DiskGoal(const ob::SpaceInformationPtr &si) : ob::GoalRegion(si)
        {
            setThreshold(0.5);
        }
        double distanceGoal(const ob::State *s) const override
        {
            const auto *se2 = s->as<ob::SE2StateSpace::StateType>();
            return std::hypot(se2->getX() - 4.0, se2->getY() - 4.0);
        }
    };
    FootprintProblem p(avin::grid::OccupancyGrid(32, 32, 0.2), avin::grid::Footprint::centauro());
    auto pdef = std::make_shared<ob::ProblemDefinition>(p.spaceInformation());
    pdef->addStartState(p.latticeState(5, 5, 0));
    pdef->setGoal(std::make_shared<DiskGoal>(p.spaceInformation()));
    auto planner = std::make_shared<LatticeAStar>(p.spaceInformation());
    planner->setProblemDefinition(pdef);
    EXPECT_EQ(planner->solve(1.0), ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE);
}

TEST(OmplLatticeAStar, PlannerDataAndBenchmarkColumns)
{
    avin::grid::Rng rng(19);
    FootprintProblem p(randomSe2Map(5), avin::grid::Footprint::centauro());
    const Query q = randomQuery(p, rng);
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(q.start.ix, q.start.iy, q.start.heading),
                             p.latticeState(q.goal.ix, q.goal.iy, q.goal.heading));
    auto planner = std::make_shared<LatticeAStar>(ss.getSpaceInformation());
    ss.setPlanner(planner);
    ASSERT_TRUE(ss.solve(10.0));
    ob::PlannerData data(p.spaceInformation());
    planner->getPlannerData(data);
    EXPECT_EQ(data.numVertices(), ss.getSolutionPath().getStateCount());
    EXPECT_EQ(data.numEdges(), ss.getSolutionPath().getStateCount() - 1);
    EXPECT_EQ(data.numStartVertices(), 1u);
    EXPECT_EQ(data.numGoalVertices(), 1u);
    EXPECT_EQ(data.properties["expansions INTEGER"], std::to_string(q.expansions));
    EXPECT_EQ(data.properties.count("search time REAL"), 1u);
    EXPECT_EQ(data.properties.count("lattice cost REAL"), 1u);

    ompl::tools::Benchmark bench(ss, "lattice");
    bench.addPlanner(std::make_shared<LatticeAStar>(ss.getSpaceInformation()));
    ompl::tools::Benchmark::Request req(2.0, 10000.0, 2, 0.05, false, false, false);
    bench.benchmark(req);
    const auto &exp = bench.getRecordedExperimentData();
    ASSERT_EQ(exp.planners.size(), 1u);
    ASSERT_EQ(exp.planners[0].runs.size(), 2u);
    for (const auto &run : exp.planners[0].runs)
    {
        EXPECT_EQ(run.at("status ENUM"), std::to_string(static_cast<int>(ob::PlannerStatus::EXACT_SOLUTION)));
        EXPECT_EQ(run.at("expansions INTEGER"), std::to_string(q.expansions));
        EXPECT_EQ(run.at("correct solution BOOLEAN"), "1");
        EXPECT_NEAR(std::stod(run.at("solution length REAL")), q.cost * 0.2, 1e-4);  // logged with 6 digits
    }
}
