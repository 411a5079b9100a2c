// ValueMapObjective: its heuristics (value map towards the goal, admissible otherwise) and BIT* with
// it (pruning off: the estimate is not admissible) finding valid exact solutions.
#include <gtest/gtest.h>

#include <cmath>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/util/Console.h>

#include "avin/grid/generators.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/value_map_objective.h"
#include "tiny_model.h"

using avin::planning::FootprintProblem;
using avin::planning::LatticePose;
using avin::planning::ValueMapObjective;
namespace ob = ompl::base;
namespace og = ompl::geometric;

TEST(OmplValueMapObjective, HeuristicsAndBITstar)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    // An open 32 x 32 map with one block between start and goal (BIT* solves it quickly).
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    for (int y = 8; y < 24; ++y)
        for (int x = 14; x < 18; ++x)
            g.set(x, y, true);
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    const auto &env = *p.world()->lattice;
    LatticePose s{5, 16, 0}, t{27, 16, 8};
    while (!env.poseValid(s.ix, s.iy, s.heading))
        ++s.ix;
    while (!env.poseValid(t.ix, t.iy, t.heading))
        --t.ix;
    const auto &tiny = avin_test::tinyModel();
    const auto model = avin::learning::Model::load(tiny.model);
    const auto cal = avin::learning::ValueCalibration::load(tiny.calibration);
    const auto vm = avin::planning::latticeValueMap(model, cal, *p.world(), s, t);
    const auto si = p.spaceInformation();
    const auto start = p.latticeState(s.ix, s.iy, s.heading), goal = p.latticeState(t.ix, t.iy, t.heading);
    auto objective = std::make_shared<ValueMapObjective>(si, p.world(), vm, goal.get());

    // towards the goal: the value map (metres) plus the turn; elsewhere: the admissible distance
    EXPECT_NEAR(objective->estimate(goal.get()), 0.0, 1e-12);
    const double expected = 0.2 * vm->costToGo(s.ix, s.iy) + p.world()->wheelRadius() * M_PI;  // heading 0 -> 8
    EXPECT_NEAR(objective->estimate(start.get()), expected, 1e-9);
    EXPECT_NEAR(objective->motionCostHeuristic(start.get(), goal.get()).value(), expected, 1e-9);
    EXPECT_NEAR(objective->costToGo(start.get(), nullptr).value(), expected, 1e-9);
    const auto mid = p.latticeState(15, 15, 3);
    EXPECT_NEAR(objective->motionCostHeuristic(start.get(), mid.get()).value(), si->distance(start.get(), mid.get()), 1e-12);
    // outside the map: the admissible distance to the goal
    const auto outside = p.state(-5.0, -5.0, 0.0);
    EXPECT_NEAR(objective->estimate(outside.get()), si->distance(outside.get(), goal.get()), 1e-12);
    // the objective's cost is still path length
    EXPECT_NEAR(objective->motionCost(start.get(), mid.get()).value(), si->distance(start.get(), mid.get()), 1e-12);

    // BIT* with it: exact, valid solutions
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(objective);
    auto bit = std::make_shared<og::BITstar>(si);
    bit->setPruning(false);
    // Return at the first solution (not at a time limit: the test must not depend on machine load);
    // the time limit is only a safety net.
    bit->setStopOnSolnImprovement(true);
    bit->setProblemDefinition(pdef);
    bit->setup();
    const auto status = bit->solve(ob::timedPlannerTerminationCondition(60.0));
    ASSERT_EQ(ob::PlannerStatus::StatusType(status), ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
    const auto path = pdef->getSolutionPath()->as<og::PathGeometric>();
    for (std::size_t i = 1; i < path->getStateCount(); ++i)
        ASSERT_TRUE(si->checkMotion(path->getState(i - 1), path->getState(i)));
    EXPECT_NEAR(path->cost(objective).value(), path->length(), 1e-9);
}
