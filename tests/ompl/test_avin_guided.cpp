// AVINGuidedSearch: the focal bound against LatticeAStar's optimum, completeness, FCL-valid paths,
// termination, bad setups (no model, missing or foreign calibration) and parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>
#include <set>
#include <tuple>

#include <ompl/base/PlannerData.h>

#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "avin/data/dataset.h"
#include "avin/grid/generators.h"
#include "avin/grid/random.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"
#include "avin/ompl/avin_guided_search.h"
#include "avin/ompl/avin_rollout.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/lattice_astar.h"
#include "lattice_poses.h"
#include "throwing_checker.h"
#include "tiny_model.h"

using avin::planning::AVINGuidedSearch;
using avin::planning::FootprintProblem;
using avin::planning::LatticeAStar;
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace learning = avin::learning;

namespace
{
    const bool quiet = []
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
        return true;
    }();

    const avin_test::TinyModel &tiny()
    {
        return avin_test::tinyModel();
    }

    avin::grid::OccupancyGrid randomMap(std::uint64_t seed, int size = 32)
    {
        auto g = avin::grid::generateRandomRectangles(size, avin::grid::RandomRectanglesParams::se2World(size), seed);
        g.setFrame(0.2, 0.0, 0.0);
        return g;
    }

    std::shared_ptr<AVINGuidedSearch> guided(const ob::SpaceInformationPtr &si, const std::string &guide, double bound)
    {
        auto p = std::make_shared<AVINGuidedSearch>(si);
        EXPECT_TRUE(p->params().setParam("guide", guide));
        EXPECT_TRUE(p->params().setParam("bound", std::to_string(bound)));
        EXPECT_TRUE(p->params().setParam("model", tiny().model));
        return p;
    }

    /** A random query between valid lattice poses and LatticeAStar's answer to it. */
    struct Reference
    {
        avin::planning::LatticePose start, goal;
        ob::PlannerStatus::StatusType status;
        double cost;  ///< LatticeAStar's lattice cost [m] (NaN without a solution)
    };
    Reference referenceQuery(const FootprintProblem &p, avin::grid::Rng &rng)
    {
        const auto &env = *p.world()->lattice;
        Reference r;
        r.start = avin_test::randomValidPose(env, rng);
        r.goal = avin_test::randomValidPose(env, rng);
        og::SimpleSetup ref(p.spaceInformation());
        ref.setStartAndGoalStates(p.latticeState(r.start.ix, r.start.iy, r.start.heading),
                                  p.latticeState(r.goal.ix, r.goal.iy, r.goal.heading));
        auto astar = std::make_shared<LatticeAStar>(ref.getSpaceInformation());
        ref.setPlanner(astar);
        r.status = ref.solve(10.0);
        r.cost = astar->getLatticeCost();
        return r;
    }

    void expectValid(const ob::SpaceInformationPtr &si, const og::PathGeometric &path)
    {
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
            ASSERT_TRUE(si->isValid(path.getState(i)));
        for (std::size_t i = 1; i < path.getStateCount(); ++i)
            ASSERT_TRUE(si->checkMotion(path.getState(i - 1), path.getState(i))) << "segment " << i;
    }
}  // namespace

TEST(OmplAVINGuided, FocalBoundCompletenessAndValidPaths)
{
    avin::grid::Rng rng(77);
    int solved = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed)
    {
        FootprintProblem p(randomMap(seed), avin::grid::Footprint::centauro());
        const auto &env = *p.world()->lattice;
        for (int q = 0; q < 4; ++q)
        {
            const Reference r = referenceQuery(p, rng);
            const auto &s = r.start, &t = r.goal;
            const auto refStatus = r.status;
            for (const std::string guide : {"avin", "classical"})
                for (const double w : {1.0, 1.05, 1.5})
                {
                    og::SimpleSetup ss(p.spaceInformation());
                    ss.setStartAndGoalStates(p.latticeState(s.ix, s.iy, s.heading), p.latticeState(t.ix, t.iy, t.heading));
                    auto planner = guided(ss.getSpaceInformation(), guide, w);
                    ss.setPlanner(planner);
                    const ob::PlannerStatus::StatusType status = ss.solve(10.0);
                    ASSERT_EQ(status, refStatus) << guide << " w " << w << " seed " << seed;
                    if (status != ob::PlannerStatus::EXACT_SOLUTION)
                        continue;
                    EXPECT_LE(planner->getLatticeCost(), w * r.cost + 1e-9) << guide << " w " << w;
                    EXPECT_GE(planner->getLatticeCost(), r.cost - 1e-9);
                    expectValid(p.spaceInformation(), ss.getSolutionPath());
                    if (guide == "avin")
                    {
                        EXPECT_EQ(planner->getNetworkCallsMade(), 1u);
                    }
                    else
                    {
                        EXPECT_EQ(planner->getNetworkCallsMade(), 0u);
                    }
                }
            solved += refStatus == ob::PlannerStatus::EXACT_SOLUTION;
        }
    }
    EXPECT_GT(solved, 8);
}

TEST(OmplAVINGuided, WeightedModeAndUnreachableGoal)
{
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    for (int iy = 0; iy < 32; ++iy)
        g.set(16, iy, true);
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(5, 16, 0), p.latticeState(26, 16, 0));
    auto planner = guided(ss.getSpaceInformation(), "avin", 2.0);
    ASSERT_TRUE(planner->params().setParam("mode", "weighted"));
    ss.setPlanner(planner);
    EXPECT_EQ(ss.solve(10.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
    expectValid(p.spaceInformation(), ss.getSolutionPath());
    // reachable: an exact, valid path
    FootprintProblem q(randomMap(3), avin::grid::Footprint::centauro());
    og::SimpleSetup reach(q.spaceInformation());
    const auto &env = *q.world()->lattice;
    int sx = 16, sy = 16;
    while (!env.poseValid(sx, sy, 0))
        ++sx;
    int gx = 4, gy = 4;
    while (!env.poseValid(gx, gy, 4))
        ++gy;
    reach.setStartAndGoalStates(q.latticeState(sx, sy, 0), q.latticeState(gx, gy, 4));
    auto w = guided(reach.getSpaceInformation(), "avin", 2.0);
    ASSERT_TRUE(w->params().setParam("mode", "weighted"));
    reach.setPlanner(w);
    og::SimpleSetup ref(q.spaceInformation());
    ref.setStartAndGoalStates(q.latticeState(sx, sy, 0), q.latticeState(gx, gy, 4));
    ref.setPlanner(std::make_shared<LatticeAStar>(ref.getSpaceInformation()));
    const ob::PlannerStatus::StatusType refStatus = ref.solve(10.0);
    EXPECT_EQ(ob::PlannerStatus::StatusType(reach.solve(10.0)), refStatus);
    if (refStatus == ob::PlannerStatus::EXACT_SOLUTION)
        expectValid(q.spaceInformation(), reach.getSolutionPath());
}

TEST(OmplAVINGuided, TerminationAndClear)
{
    FootprintProblem p(avin::grid::OccupancyGrid(48, 48, 0.2), avin::grid::Footprint::centauro());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(3, 3, 0), p.latticeState(44, 44, 8));
    auto planner = guided(ss.getSpaceInformation(), "classical", 1.0);
    ASSERT_TRUE(planner->params().setParam("heuristic", "zero"));  // many expansions
    ss.setPlanner(planner);
    ss.setup();
    int checks = 0;
    const auto status = ss.solve(ob::PlannerTerminationCondition([&checks] { return ++checks > 4; }));
    EXPECT_TRUE(status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION);
    EXPECT_GE(planner->getExpansions(), 3u * 256u);
    EXPECT_LE(planner->getExpansions(), 5u * 256u + 1);
    // clear, then the same query again without a limit: an exact solution, the same each time
    ASSERT_TRUE(planner->params().setParam("heuristic", "dijkstra2d_turn"));
    planner->clear();
    ss.getProblemDefinition()->clearSolutionPaths();
    ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
    const double first = planner->getLatticeCost();
    const auto expansions = planner->getExpansions();
    planner->clear();
    ss.getProblemDefinition()->clearSolutionPaths();
    ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner->getLatticeCost(), first);
    EXPECT_EQ(planner->getExpansions(), expansions);
}

TEST(OmplAVINGuided, BadSetupsAndParameters)
{
    FootprintProblem p(avin::grid::OccupancyGrid(32, 32, 0.2), avin::grid::Footprint::centauro());
    auto solveWith = [&](const std::function<void(AVINGuidedSearch &)> &configure) {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.latticeState(5, 5, 0), p.latticeState(25, 25, 4));
        auto planner = std::make_shared<AVINGuidedSearch>(ss.getSpaceInformation());
        configure(*planner);
        ss.setPlanner(planner);
        return ss.solve(5.0);
    };
    EXPECT_EQ(solveWith([](AVINGuidedSearch &) {}), ob::PlannerStatus::CRASH);  // guide avin, no model
    EXPECT_EQ(solveWith([](AVINGuidedSearch &g) { g.setGuide("classical"); }), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(solveWith([](AVINGuidedSearch &g) { g.setModel(tiny().model); }), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(solveWith([](AVINGuidedSearch &g) { g.setModel("/nonexistent/model.pt"); }), ob::PlannerStatus::CRASH);
    EXPECT_EQ(solveWith([](AVINGuidedSearch &g) {
                  g.setModel(tiny().model);
                  g.setCalibration("/nonexistent/calib.json");
              }),
              ob::PlannerStatus::CRASH);
    // a calibration fitted for another model file
    EXPECT_EQ(solveWith([](AVINGuidedSearch &g) {
                  g.setModel(tiny().foreignModel);
                  g.setCalibration(tiny().calibration);
              }),
              ob::PlannerStatus::CRASH);
    AVINGuidedSearch planner(p.spaceInformation());
    EXPECT_FALSE(planner.params().setParam("mode", "greedy"));
    EXPECT_FALSE(planner.params().setParam("bound", "0.5"));
    EXPECT_FALSE(planner.params().setParam("guide", "oracle"));
    EXPECT_FALSE(planner.params().setParam("network_calls", "0"));
    EXPECT_FALSE(planner.params().hasParam("weight"));
    EXPECT_TRUE(planner.params().setParam("network_calls", "3"));
    EXPECT_EQ(planner.getNetworkCalls(), 3);
    EXPECT_EQ(planner.getName(), "AVINGuidedSearch");
    const auto &props = planner.getPlannerProgressProperties();
    EXPECT_TRUE(props.count("network calls INTEGER"));
    EXPECT_TRUE(props.count("expansions INTEGER"));
}

namespace
{
    std::shared_ptr<AVINGuidedSearch> repair(const ob::SpaceInformationPtr &si, double bound = 1.0)
    {
        auto p = std::make_shared<AVINGuidedSearch>(si);
        EXPECT_TRUE(p->params().setParam("mode", "repair"));
        EXPECT_TRUE(p->params().setParam("bound", std::to_string(bound)));
        EXPECT_TRUE(p->params().setParam("model", tiny().se2Model));
        return p;
    }
}  // namespace

// Mode repair: the rollout of an (untrained) AVIN-SE2 policy, then a focal search from where it came
// nearest: exact exactly where LatticeAStar is exact, never cheaper than the optimum, FCL-valid.
TEST(OmplAVINGuided, RepairIsCompleteWithValidPaths)
{
    avin::grid::Rng rng(78);
    int exact = 0, repaired = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed)
    {
        FootprintProblem p(randomMap(seed), avin::grid::Footprint::centauro());
        const auto &env = *p.world()->lattice;
        for (int q = 0; q < 3; ++q)
        {
            const Reference r = referenceQuery(p, rng);
            const auto &s = r.start, &t = r.goal;
            const auto refStatus = r.status;

            og::SimpleSetup ss(p.spaceInformation());
            ss.setStartAndGoalStates(p.latticeState(s.ix, s.iy, s.heading), p.latticeState(t.ix, t.iy, t.heading));
            auto planner = repair(ss.getSpaceInformation());
            ss.setPlanner(planner);
            const ob::PlannerStatus::StatusType status = ss.solve(30.0);
            ASSERT_EQ(status, refStatus) << "seed " << seed << " query " << q;
            EXPECT_GE(planner->getNetworkCallsMade(), 1u);
            EXPECT_EQ(planner->getNetworkCallsMade(), planner->getRolloutSteps());
            if (status != ob::PlannerStatus::EXACT_SOLUTION)
                continue;
            ++exact;
            EXPECT_GE(planner->getLatticeCost(), r.cost - 1e-9);
            expectValid(p.spaceInformation(), ss.getSolutionPath());
            // the lattice path is a chain of lattice motions without a repeated pose
            const auto &lp = planner->getLatticePath();
            std::set<std::tuple<int, int, int>> seen;
            for (const auto &x : lp)
                EXPECT_TRUE(seen.insert({x.ix, x.iy, x.heading}).second) << "repeated pose";
            // no search when the rollout reached the goal by itself
            ob::PlannerData data(ss.getSpaceInformation());
            planner->getPlannerData(data);
            if (data.properties.at("rollout reached goal BOOLEAN") == "1")
            {
                EXPECT_EQ(planner->getExpansions(), 0u);
            }
            else
            {
                EXPECT_GT(planner->getExpansions(), 0u);
                ++repaired;
            }
        }
    }
    EXPECT_GT(exact, 6);
    EXPECT_GT(repaired, 0);  // the untrained policy fails somewhere, the search repairs it
}

TEST(OmplAVINGuided, RepairUnreachableGoalTerminationAndBadModels)
{
    // a wall splits the map: the goal side cannot be reached; the search after the rollout proves it
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    for (int y = 0; y < 32; ++y)
        g.set(16, y, true);
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.latticeState(5, 16, 0), p.latticeState(27, 16, 0));
        auto planner = repair(ss.getSpaceInformation());
        ss.setPlanner(planner);
        EXPECT_EQ(ss.solve(30.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
        expectValid(p.spaceInformation(), ss.getSolutionPath());
        EXPECT_GT(planner->getExpansions(), 0u);
    }
    // termination: polled after every network call
    {
        FootprintProblem open(avin::grid::OccupancyGrid(48, 48, 0.2), avin::grid::Footprint::centauro());
        og::SimpleSetup ss(open.spaceInformation());
        ss.setStartAndGoalStates(open.latticeState(3, 3, 0), open.latticeState(44, 44, 8));
        auto planner = repair(ss.getSpaceInformation());
        ss.setPlanner(planner);
        ss.setup();
        int checks = 0;
        const auto status = ss.solve(ob::PlannerTerminationCondition([&checks] { return ++checks > 3; }));
        EXPECT_TRUE(status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION ||
                    status == ob::PlannerStatus::EXACT_SOLUTION);
        EXPECT_LE(planner->getNetworkCallsMade(), 3u);
        EXPECT_EQ(planner->getExpansions(), 0u);
        // clear(): the same query without a limit is exact
        planner->clear();
        EXPECT_EQ(planner->getRolloutSteps(), 0u);
        ss.getProblemDefinition()->clearSolutionPaths();
        EXPECT_EQ(ss.solve(30.0), ob::PlannerStatus::EXACT_SOLUTION);
    }
    // repair needs an AVIN-SE2 model: none, a 2D one, a missing file -> CRASH
    auto solveWith = [&](const std::string &model) {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.latticeState(5, 16, 0), p.latticeState(8, 20, 4));
        auto planner = std::make_shared<AVINGuidedSearch>(ss.getSpaceInformation());
        EXPECT_TRUE(planner->params().setParam("mode", "repair"));
        if (!model.empty())
            EXPECT_TRUE(planner->params().setParam("model", model));
        ss.setPlanner(planner);
        return ss.solve(5.0);
    };
    EXPECT_EQ(solveWith(""), ob::PlannerStatus::CRASH);
    EXPECT_EQ(solveWith(tiny().model), ob::PlannerStatus::CRASH);
    EXPECT_EQ(solveWith("/nonexistent/model.pt"), ob::PlannerStatus::CRASH);
    EXPECT_EQ(solveWith(tiny().se2Model), ob::PlannerStatus::EXACT_SOLUTION);
}

// The Planner contract, for every SE(2) lattice planner of the library in each of its modes:
// invalid start/goal -> INVALID_START/INVALID_GOAL, exceptions inside solve() -> CRASH, a
// termination condition that turns true after N checks stops it, clear() resets per-query state
// (the same query gives the same answer).
TEST(OmplLatticePlanners, EveryPlannerKeepsTheContract)
{
    struct Variant
    {
        std::string name;
        std::function<ob::PlannerPtr(const ob::SpaceInformationPtr &, const avin::planning::FootprintWorldPtr &)> make;
    };
    auto guidedWith = [](std::string mode, std::string guide, std::string model) {
        return [mode, guide, model](const ob::SpaceInformationPtr &si, const avin::planning::FootprintWorldPtr &w) {
            auto g = std::make_shared<AVINGuidedSearch>(si, w);
            EXPECT_TRUE(g->params().setParam("mode", mode));
            EXPECT_TRUE(g->params().setParam("guide", guide));
            if (!model.empty())
                EXPECT_TRUE(g->params().setParam("model", model));
            return ob::PlannerPtr(g);
        };
    };
    const std::vector<Variant> variants = {
        {"LatticeAStar",
         [](const ob::SpaceInformationPtr &si, const avin::planning::FootprintWorldPtr &w) {
             return ob::PlannerPtr(std::make_shared<LatticeAStar>(si, w));
         }},
        {"focal/avin", guidedWith("focal", "avin", tiny().model)},
        {"focal/classical", guidedWith("focal", "classical", "")},
        {"weighted/avin", guidedWith("weighted", "avin", tiny().model)},
        {"repair", guidedWith("repair", "classical", tiny().se2Model)},
        {"AVINRollout",
         [](const ob::SpaceInformationPtr &si, const avin::planning::FootprintWorldPtr &w) {
             auto r = std::make_shared<avin::planning::AVINRollout>(si, w);
             EXPECT_TRUE(r->params().setParam("model", tiny().se2Model));
             return ob::PlannerPtr(r);
         }},
    };
    avin::grid::OccupancyGrid g(40, 40, 0.2);
    g.set(10, 12, true);
    FootprintProblem p(g, avin::grid::Footprint::centauro());
    const auto good = p.latticeState(20, 20, 0), far = p.latticeState(34, 30, 4);
    const auto blocked = p.latticeState(8, 10, 0);  // a wheel on cell (10, 12)
    ASSERT_FALSE(p.spaceInformation()->isValid(blocked.get()));
    for (const auto &v : variants)
    {
        SCOPED_TRACE(v.name);
        auto solveOnce = [&](const ob::ScopedState<ob::SE2StateSpace> &s, const ob::ScopedState<ob::SE2StateSpace> &t,
                             const ob::PlannerTerminationCondition &ptc) {
            og::SimpleSetup ss(p.spaceInformation());
            ss.setStartAndGoalStates(s, t);
            ss.setPlanner(v.make(ss.getSpaceInformation(), p.world()));
            ss.setup();
            return ob::PlannerStatus::StatusType(ss.getPlanner()->solve(ptc));
        };
        const auto plenty = ob::timedPlannerTerminationCondition(60.0);
        EXPECT_EQ(solveOnce(blocked, good, plenty), ob::PlannerStatus::INVALID_START);
        EXPECT_EQ(solveOnce(good, blocked, plenty), ob::PlannerStatus::INVALID_GOAL);
        EXPECT_EQ(solveOnce(p.state(-5.0, 3.0, 0.0), good, plenty), ob::PlannerStatus::INVALID_START);
        // terminated at once: nothing exact (the first check comes before any search or network call)
        const auto st = solveOnce(good, far, ob::plannerAlwaysTerminatingCondition());
        EXPECT_TRUE(st == ob::PlannerStatus::TIMEOUT || st == ob::PlannerStatus::APPROXIMATE_SOLUTION) << st;
        // exceptions inside solve(): a validity checker that throws after a few calls
        for (int after : {0, 3})
        {
            auto si = std::make_shared<ob::SpaceInformation>(p.stateSpace());
            si->setStateValidityChecker(std::make_shared<avin_test::ThrowingChecker>(si, after));
            si->setup();
            auto pdef = std::make_shared<ob::ProblemDefinition>(si);
            pdef->setStartAndGoalStates(p.state(4.05, 4.07, 0.1), far);
            auto planner = v.make(si, p.world());
            planner->setProblemDefinition(pdef);
            planner->setup();
            EXPECT_EQ(ob::PlannerStatus::StatusType(planner->solve(plenty)), ob::PlannerStatus::CRASH) << after;
        }
        // clear(): the same query twice gives the same path
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(good, far);
        ss.setPlanner(v.make(ss.getSpaceInformation(), p.world()));
        const auto first = ob::PlannerStatus::StatusType(ss.solve(60.0));
        ASSERT_TRUE(first == ob::PlannerStatus::EXACT_SOLUTION || first == ob::PlannerStatus::APPROXIMATE_SOLUTION);
        const auto states = ss.getSolutionPath().getStateCount();
        const double length = ss.getSolutionPath().length();
        ss.getPlanner()->clear();
        ss.getProblemDefinition()->clearSolutionPaths();
        EXPECT_EQ(ob::PlannerStatus::StatusType(ss.solve(60.0)), first);
        EXPECT_EQ(ss.getSolutionPath().getStateCount(), states);
        EXPECT_DOUBLE_EQ(ss.getSolutionPath().length(), length);
        if (v.name != "AVINRollout")
        {
            EXPECT_EQ(first, ob::PlannerStatus::EXACT_SOLUTION);  // complete planners
        }
    }
}
