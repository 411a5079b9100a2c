// AVINRollout (SE(2) lattice) and Grid2DAVINRollout (2D grid): the trained 2D model against the data
// layer's independent rollout (data::rollout) step for step, valid paths, success rate, subgoals for
// goals outside the window, oscillation, termination after N checks, clear(), bad models and
// invalid queries; the SE(2) planner's contract with a tiny untrained AVIN-SE2 model.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include <unistd.h>

#include <ompl/base/PlannerData.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "../../src/ompl/rollout_core.h"
#include "avin/data/dataset.h"
#include "avin/data/rollout.h"
#include "avin/grid/generators.h"
#include "avin/grid/random.h"
#include "avin/learning/model.h"
#include "avin/ompl/avin_rollout.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/ompl/grid2d_astar.h"
#include "avin/ompl/grid2d_avin_rollout.h"
#include "avin/ompl/grid2d_problem.h"
#include "avin/search/grid2d.h"
#include "lattice_poses.h"
#include "throwing_checker.h"
#include "tiny_model.h"

using avin::planning::AVINRollout;
using avin::planning::FootprintProblem;
using avin::planning::Grid2DAVINRollout;
using avin::planning::Grid2DProblem;
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace learning = avin::learning;
namespace data = avin::data;

namespace
{
    const bool quiet = []
    {
        ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
        return true;
    }();

    const std::string &model2D()
    {
        static const std::string path = std::string(AVIN_SOURCE_DIR) + "/models/avin2d_grid2d_32.pt";
        return path;
    }

    /** A tiny untrained AVIN-SE2 model, written once to a temporary file. */
    const std::string &modelSE2()
    {
        return avin_test::tinyModel().se2Model;
    }

    void expectValidPath(const ob::SpaceInformationPtr &si, const og::PathGeometric &path)
    {
        ASSERT_GE(path.getStateCount(), 1u);
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
            ASSERT_TRUE(si->isValid(path.getState(i))) << "state " << i;
        for (std::size_t i = 1; i < path.getStateCount(); ++i)
            ASSERT_TRUE(si->checkMotion(path.getState(i - 1), path.getState(i))) << "segment " << i;
    }

    std::string referenceOutcome(data::RolloutOutcome o)
    {
        return o == data::RolloutOutcome::Success ? "goal" : data::outcomeName(o);
    }

    std::shared_ptr<Grid2DAVINRollout> rollout2D(const ob::SpaceInformationPtr &si, const std::string &model = model2D())
    {
        auto p = std::make_shared<Grid2DAVINRollout>(si);
        EXPECT_TRUE(p->params().setParam("model", model));
        return p;
    }

    /** Whether the goal stays inside the window at every pose of @p path but the last. */
    std::size_t firstPoseWithGoalOutside(const std::vector<data::Pose> &path, const data::Pose &goal, int window)
    {
        for (std::size_t i = 0; i < path.size(); ++i)
            if (!avin::planning::detail::goalInWindow(path[i], goal, window))
                return i;
        return path.size();
    }
}  // namespace

// The stall rule: a rollout whose progress estimate never improves stops after stallSteps
// actions; one that always improves is not stopped by it.
TEST(OmplRolloutCore, StallRuleStopsARolloutThatGetsNoCloser)
{
    FootprintProblem p(avin::grid::OccupancyGrid(40, 40, 0.2), avin::grid::Footprint::centauro());
    const auto &env = *p.world()->lattice;
    const auto model = learning::Model::load(avin_test::tinyModel().se2Model);
    const int start = env.stateId(20, 20, 0);
    double fieldSeconds = 0.0;
    auto run = [&](std::function<double(const data::Pose &)> progress, int stallSteps) {
        return avin::planning::detail::runLatticeRollout(model, env, p.world()->grid, start, 35, 35, 4, 200, true, {},
                                                         {}, fieldSeconds, std::move(progress), stallSteps);
    };
    using avin::planning::detail::RolloutStop;
    const auto flat = run([](const data::Pose &) { return 1.0; }, 3);
    if (flat.stop == RolloutStop::Stalled)
    {
        EXPECT_EQ(flat.actions.size(), 3u);
    }
    else
    {
        // the untrained policy may collide or cycle before the third action
        EXPECT_LT(flat.actions.size(), 3u) << avin::planning::detail::rolloutStopName(flat.stop);
    }
    int calls = 0;
    const auto improving = run([&calls](const data::Pose &) { return -static_cast<double>(++calls); }, 1);
    EXPECT_NE(improving.stop, RolloutStop::Stalled);
    const auto off = run([](const data::Pose &) { return 1.0; }, 0);  // stallSteps 0: the rule is off
    EXPECT_NE(off.stop, RolloutStop::Stalled);
    EXPECT_STREQ(avin::planning::detail::rolloutStopName(RolloutStop::Stalled), "stalled");
}

TEST(OmplRolloutCore, SubgoalIsTheWindowCellWithTheLeastCostToGo)
{
    // A wall between the robot and a far goal with a gap at the top: the Euclidean-nearest window
    // cell to the goal is behind the wall's dead end, the subgoal must follow the detour.
    avin::grid::OccupancyGrid g(64, 20);
    for (int y = 0; y < 17; ++y)
        g.set(14, y, true);
    const avin::search::Grid2DEnvironment env(g);
    const auto field = avin::search::costToGoField2D(env, 60, 2);
    int x = -1, y = -1;
    ASSERT_TRUE(avin::planning::detail::selectSubgoal(field, 64, 20, {4, 2, 0}, 16, x, y));
    // window x in [-4, 12), y in [-6, 10): all window cells are left of the wall; the least
    // cost-to-go is on the window's top row (closest to the gap at y >= 17), at its right edge.
    double best = std::numeric_limits<double>::infinity();
    for (int wy = 0; wy < 10; ++wy)
        for (int wx = 0; wx < 12; ++wx)
            best = std::min(best, field[static_cast<std::size_t>(wy) * 64 + wx]);
    EXPECT_EQ(field[static_cast<std::size_t>(y) * 64 + x], best);
    EXPECT_EQ(y, 9);
    EXPECT_EQ(x, 11);
    EXPECT_FALSE(avin::planning::detail::goalInWindow({4, 2, 0}, {60, 2, 0}, 16));
    EXPECT_TRUE(avin::planning::detail::goalInWindow({4, 2, 0}, {11, 9, 0}, 16));
    EXPECT_FALSE(avin::planning::detail::goalInWindow({4, 2, 0}, {12, 9, 0}, 16));
    // no finite cell in the window: no subgoal
    std::vector<double> none(field.size(), std::numeric_limits<double>::infinity());
    EXPECT_FALSE(avin::planning::detail::selectSubgoal(none, 64, 20, {4, 2, 0}, 16, x, y));
}

TEST(OmplGrid2DAVINRollout, MatchesDataRolloutValidPathsAndSuccess)
{
    data::GenerateOptions go;
    go.kind = data::DatasetKind::Grid2D;
    go.size = 32;
    go.numEnvironments = 8;
    go.tasksPerEnvironment = 7;
    go.seed = 424242;  // not the training seed (1)
    go.threads = 1;
    const data::Dataset ds = data::generateDataset(go);
    const learning::Model model = learning::Model::load(model2D());
    learning::Model::setThreads(1);
    const int window = model.config().mapSize;

    int tasks = 0, exact = 0, exactWithin2x = 0, matchedFully = 0, withSubgoal = 0;
    std::map<std::string, int> outcomes;
    std::vector<double> ms;
    for (const auto &env : ds.environments)
    {
        Grid2DProblem p(env.map);
        for (const auto &t : env.tasks)
        {
            ++tasks;
            // The reference: the data layer's rollout, batch 1, the planner's default step limit.
            data::RolloutTask rt{&env.map, env.start, t.goal, 4 * (32 + 32), t.cost};
            data::RolloutOptions ro;
            ro.windowSize = window;
            ro.maxBatch = 1;
            const data::RolloutResult ref = data::rollout({rt}, model.policy(), ro)[0];

            for (const bool subgoals : {true, false})
            {
                og::SimpleSetup ss(p.spaceInformation());
                ss.setStartAndGoalStates(p.cellState(env.start.x, env.start.y), p.cellState(t.goal.x, t.goal.y));
                auto planner = rollout2D(ss.getSpaceInformation());
                planner->setSubgoals(subgoals);
                ss.setPlanner(planner);
                ss.setup();
                const auto t0 = std::chrono::steady_clock::now();
                const ob::PlannerStatus status = ss.solve(30.0);
                const double elapsed = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION ||
                            status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
                    << status.asString();
                const auto &path = ss.getSolutionPath();
                expectValidPath(ss.getSpaceInformation(), path);
                ASSERT_EQ(status == ob::PlannerStatus::EXACT_SOLUTION, planner->getRolloutOutcome() == "goal");
                const auto &got = planner->getRollout();
                ASSERT_FALSE(got.empty());
                EXPECT_EQ(got.front(), env.start);
                if (!subgoals)
                {
                    // Without subgoals the planner is the data layer's rollout, step for step.
                    ASSERT_EQ(got, ref.path) << "task " << tasks;
                    EXPECT_EQ(planner->getRolloutOutcome(), referenceOutcome(ref.outcome)) << "task " << tasks;
                    EXPECT_EQ(planner->getSteps(), static_cast<std::size_t>(ref.steps));
                    EXPECT_EQ(planner->getSubgoalSteps(), 0u);
                    continue;
                }
                ms.push_back(elapsed);
                ++outcomes[planner->getRolloutOutcome()];
                // With subgoals: identical while the goal is in the window (the reference's first pose
                // with the goal outside is the last one where both must still agree).
                const std::size_t k = firstPoseWithGoalOutside(ref.path, t.goal, window);
                if (k == ref.path.size())
                {
                    ASSERT_EQ(got, ref.path) << "task " << tasks;
                    EXPECT_EQ(planner->getRolloutOutcome(), referenceOutcome(ref.outcome));
                    EXPECT_EQ(planner->getSubgoalSteps(), 0u);
                    ++matchedFully;
                }
                else
                {
                    ASSERT_GT(got.size(), k);
                    EXPECT_TRUE(std::equal(ref.path.begin(), ref.path.begin() + static_cast<long>(k + 1), got.begin()))
                        << "task " << tasks;
                    ++withSubgoal;
                }
                if (status == ob::PlannerStatus::EXACT_SOLUTION)
                {
                    ++exact;
                    exactWithin2x += planner->getSteps() <= 2 * (t.path.size() - 1);
                    EXPECT_EQ(path.getStateCount(), got.size());
                    // the exact path ends at the goal state, and its length is the rollout's cost
                    EXPECT_LT(ss.getSpaceInformation()->distance(path.getState(path.getStateCount() - 1),
                                                                 p.cellState(t.goal.x, t.goal.y).get()),
                              1e-9);
                    const auto actions = data::pathActions(got, data::DatasetKind::Grid2D, 1);
                    double cost = 0;
                    for (const int a : actions)
                        cost += avin::search::moveCost2D(a);
                    EXPECT_NEAR(path.length(), cost * env.map.resolution(), 1e-9);
                    EXPECT_GE(cost, t.cost - 1e-9);  // never shorter than the expert's optimum
                }
                else
                {
                    // approximate: the rollout's prefix up to the visited cell nearest to the goal
                    EXPECT_LE(path.getStateCount(), got.size());
                }
                EXPECT_GE(planner->getNetworkCallsMade(), planner->getSteps());
                EXPECT_GT(planner->getInferenceTime(), 0.0);
            }
        }
    }
    const double rate = static_cast<double>(exact) / tasks;
    std::sort(ms.begin(), ms.end());
    double mean = 0;
    for (double v : ms)
        mean += v;
    mean /= ms.size();
    std::cout << "[ rollout2D ] tasks " << tasks << ", exact " << exact << " (" << 100.0 * rate << " %), within 2x expert "
              << exactWithin2x << ", full-match " << matchedFully << ", with subgoal " << withSubgoal
              << "; time/path mean " << mean << " ms, median " << ms[ms.size() / 2] << " ms; outcomes:";
    for (const auto &[k, v] : outcomes)
        std::cout << " " << k << "=" << v;
    std::cout << std::endl;
    EXPECT_GE(tasks, 50);
    EXPECT_GE(rate, 0.5);
    EXPECT_GT(matchedFully, tasks / 2);
}

// A model trained with corner cutting, on problems that allow it: the planner moves by the problem's
// GridMotionValidator rule (its corner_cutting follows it), step for step the data layer's rollout
// under the same rule, and the paths it returns pass that validator, corner cuts included.
TEST(OmplGrid2DAVINRollout, FollowsTheProblemsCornerCuttingRule)
{
    const std::string ccModel = std::string(AVIN_SOURCE_DIR) + "/models/avin2d_grid2d_32_f64_cc.pt";
    ASSERT_EQ(learning::cardCornerCutting(ccModel), std::optional<bool>(true));
    ASSERT_EQ(learning::cardCornerCutting("/nonexistent/model.pt"), std::nullopt);
    data::GenerateOptions go;
    go.kind = data::DatasetKind::Grid2D;
    go.size = 32;
    go.numEnvironments = 4;
    go.tasksPerEnvironment = 7;
    go.seed = 515151;  // not the training seed (1)
    go.threads = 1;
    go.cornerCutting = true;
    const data::Dataset ds = data::generateDataset(go);
    const learning::Model model = learning::Model::load(ccModel);
    learning::Model::setThreads(1);

    int tasks = 0, reached = 0, cornerCuts = 0;
    for (const auto &env : ds.environments)
    {
        for (const bool worldCuts : {true, false})
        {
            Grid2DProblem p(env.map, 0.0, worldCuts);
            for (const auto &t : env.tasks)
            {
                data::RolloutTask rt{&env.map, env.start, t.goal, 4 * (32 + 32), t.cost};
                data::RolloutOptions ro;
                ro.windowSize = model.config().mapSize;
                ro.maxBatch = 1;
                ro.cornerCutting = worldCuts;
                const data::RolloutResult ref = data::rollout({rt}, model.policy(), ro)[0];

                og::SimpleSetup ss(p.spaceInformation());
                ss.setStartAndGoalStates(p.cellState(env.start.x, env.start.y), p.cellState(t.goal.x, t.goal.y));
                auto planner = rollout2D(ss.getSpaceInformation(), ccModel);
                planner->setSubgoals(false);
                ss.setPlanner(planner);
                ss.setup();
                EXPECT_EQ(planner->getCornerCutting(), worldCuts);
                const ob::PlannerStatus status = ss.solve(30.0);
                ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION ||
                            status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
                    << status.asString();
                ASSERT_EQ(planner->getRollout(), ref.path) << "task " << tasks << ", corner cutting " << worldCuts;
                expectValidPath(ss.getSpaceInformation(), ss.getSolutionPath());
                if (!worldCuts)
                    continue;
                ++tasks;
                reached += status == ob::PlannerStatus::EXACT_SOLUTION;
                for (std::size_t i = 1; i < ref.path.size(); ++i)
                {
                    const data::Pose &a = ref.path[i - 1], &b = ref.path[i];
                    cornerCuts += a.x != b.x && a.y != b.y &&
                                  (env.map.occupied(b.x, a.y) || env.map.occupied(a.x, b.y));
                }
            }
        }
    }
    std::cout << "[ corner cutting ] tasks " << tasks << ", reached " << reached << ", corner cuts " << cornerCuts
              << std::endl;
    EXPECT_GE(reached, tasks / 2);
    EXPECT_GT(cornerCuts, 0);  // the rule was exercised: those moves fail a strict validator
}

namespace
{
    /** 64 x 64, open but for two short walls: an easy map larger than the 32-cell window. */
    avin::grid::OccupancyGrid openMap64()
    {
        avin::grid::OccupancyGrid g(64, 64);
        for (int i = 20; i < 30; ++i)
        {
            g.set(i, 40, true);
            g.set(40, i, true);
        }
        return g;
    }
}  // namespace

TEST(OmplGrid2DAVINRollout, GoalOutsideTheWindowIsReachedViaSubgoals)
{
    // Start and goal 28..43 cells apart: the goal is outside the 32-cell window at the start. (Starts
    // near the map border are avoided: the model was trained with the robot at the centre of a
    // 32 x 32 map, and large out-of-map blocks in its window are outside its training distribution.)
    Grid2DProblem p(openMap64());
    const int cases[][4] = {{20, 20, 58, 58}, {10, 32, 60, 32}, {12, 12, 55, 50},
                            {50, 12, 12, 50}, {15, 45, 50, 15}, {32, 32, 60, 60}};
    for (const auto &c : cases)
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.cellState(c[0], c[1]), p.cellState(c[2], c[3]));
        auto planner = rollout2D(ss.getSpaceInformation());
        ss.setPlanner(planner);
        ASSERT_EQ(ss.solve(60.0), ob::PlannerStatus::EXACT_SOLUTION)
            << planner->getRolloutOutcome() << " from (" << c[0] << ", " << c[1] << ")";
        expectValidPath(ss.getSpaceInformation(), ss.getSolutionPath());
        EXPECT_GT(planner->getSubgoalSteps(), 5u);
        EXPECT_LT(planner->getSubgoalSteps(), planner->getNetworkCallsMade());  // the goal shows up at the end
        EXPECT_EQ(planner->getRollout().back(), (data::Pose{c[2], c[3], 0}));
        // planner data: the solution path as a chain from the start to the marked goal
        ob::PlannerData pd(ss.getSpaceInformation());
        planner->getPlannerData(pd);
        EXPECT_EQ(pd.numVertices(), ss.getSolutionPath().getStateCount());
        EXPECT_EQ(pd.numStartVertices(), 1u);
        EXPECT_EQ(pd.numGoalVertices(), 1u);
        EXPECT_EQ(pd.properties["network calls INTEGER"], std::to_string(planner->getNetworkCallsMade()));
        EXPECT_EQ(pd.properties["oscillation BOOLEAN"], "0");
    }
}

TEST(OmplGrid2DAVINRollout, OscillationGivesAnApproximateSolution)
{
    // The goal sealed in a box: unreachable, but inside the window. A rollout that neither collides
    // nor oscillates would need more distinct cells than the step limit allows; each crafted case
    // ends in a collision or an oscillation, and at least one of them oscillates.
    int oscillations = 0;
    for (int variant = 0; variant < 6; ++variant)
    {
        avin::grid::OccupancyGrid g(32, 32);
        const int gx = 20 + variant % 3, gy = 16 + variant / 3 * 4;
        for (int d = -2; d <= 2; ++d)
        {
            g.set(gx + d, gy - 2, true);
            g.set(gx + d, gy + 2, true);
            g.set(gx - 2, gy + d, true);
            g.set(gx + 2, gy + d, true);
        }
        Grid2DProblem p(g);
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.cellState(8, 16), p.cellState(gx, gy));
        auto planner = rollout2D(ss.getSpaceInformation());
        ASSERT_TRUE(planner->params().setParam("max_steps", "5000"));
        ss.setPlanner(planner);
        ASSERT_EQ(ss.solve(30.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
        expectValidPath(ss.getSpaceInformation(), ss.getSolutionPath());
        const std::string outcome = planner->getRolloutOutcome();
        ASSERT_TRUE(outcome == "oscillation" || outcome == "collision") << outcome;
        if (outcome != "oscillation")
            continue;
        ++oscillations;
        const auto &r = planner->getRollout();
        // the last pose repeats an earlier one, all others are distinct
        EXPECT_NE(std::find(r.begin(), r.end() - 1, r.back()), r.end() - 1);
        std::set<std::pair<int, int>> cells;
        for (std::size_t i = 0; i + 1 < r.size(); ++i)
            EXPECT_TRUE(cells.insert({r[i].x, r[i].y}).second);
        EXPECT_LT(planner->getSteps(), 5000u);
        // the approximate path has no cycle: at most the distinct cells of the rollout
        EXPECT_LE(ss.getSolutionPath().getStateCount(), r.size());
        ob::PlannerData pd(ss.getSpaceInformation());
        planner->getPlannerData(pd);
        EXPECT_EQ(pd.numGoalVertices(), 0u);
        EXPECT_EQ(pd.properties["oscillation BOOLEAN"], "1");
        EXPECT_TRUE(ss.getProblemDefinition()->hasApproximateSolution());
    }
    EXPECT_GE(oscillations, 1);
}

TEST(OmplGrid2DAVINRollout, TerminationAfterNChecksAndClear)
{
    Grid2DProblem p(openMap64());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.cellState(20, 20), p.cellState(58, 58));
    auto planner = rollout2D(ss.getSpaceInformation());
    ss.setPlanner(planner);
    ss.setup();
    for (const int n : {1, 2, 5})
    {
        int checks = 0;
        const ob::PlannerStatus status =
            planner->solve(ob::PlannerTerminationCondition([&checks, n] { return ++checks > n; }));
        // one check before the rollout, then one after every network call
        EXPECT_EQ(status, ob::PlannerStatus::APPROXIMATE_SOLUTION);
        EXPECT_EQ(planner->getNetworkCallsMade(), static_cast<std::size_t>(n));
        EXPECT_EQ(planner->getSteps(), static_cast<std::size_t>(n - 1));
        EXPECT_EQ(planner->getRolloutOutcome(), "terminated");
        EXPECT_EQ(checks, n + 1);
        expectValidPath(ss.getSpaceInformation(), *ss.getProblemDefinition()->getSolutionPath()->as<og::PathGeometric>());
        ss.getProblemDefinition()->clearSolutionPaths();
    }
    EXPECT_EQ(planner->solve(ob::PlannerTerminationCondition([] { return true; })), ob::PlannerStatus::TIMEOUT);
    EXPECT_EQ(planner->getNetworkCallsMade(), 0u);

    // clear(): all per-query state goes; the same query again gives the same rollout
    ASSERT_EQ(planner->solve(60.0), ob::PlannerStatus::EXACT_SOLUTION);
    const auto first = planner->getRollout();
    const auto calls = planner->getNetworkCallsMade();
    planner->clear();
    EXPECT_EQ(planner->getNetworkCallsMade(), 0u);
    EXPECT_EQ(planner->getSteps(), 0u);
    EXPECT_EQ(planner->getSubgoalSteps(), 0u);
    EXPECT_EQ(planner->getInferenceTime(), 0.0);
    EXPECT_EQ(planner->getExpansions(), 0u);
    EXPECT_TRUE(planner->getRollout().empty());
    EXPECT_EQ(planner->getRolloutOutcome(), "none");
    ob::PlannerData pd(ss.getSpaceInformation());
    planner->getPlannerData(pd);
    EXPECT_EQ(pd.numVertices(), 0u);
    ss.getProblemDefinition()->clearSolutionPaths();
    ASSERT_EQ(planner->solve(60.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(planner->getRollout(), first);
    EXPECT_EQ(planner->getNetworkCallsMade(), calls);
}

TEST(OmplGrid2DAVINRollout, BadModelsInvalidQueriesAndParameters)
{
    avin::grid::OccupancyGrid g(32, 32);
    g.set(10, 10, true);
    Grid2DProblem p(g);
    auto solveWith = [&](int sx, int sy, int gx, int gy, const std::function<void(Grid2DAVINRollout &)> &configure) {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.cellState(sx, sy), p.cellState(gx, gy));
        auto planner = std::make_shared<Grid2DAVINRollout>(ss.getSpaceInformation());
        configure(*planner);
        ss.setPlanner(planner);
        return ss.solve(10.0);
    };
    EXPECT_EQ(solveWith(5, 5, 20, 20, [](Grid2DAVINRollout &) {}), ob::PlannerStatus::CRASH);  // no model
    EXPECT_EQ(solveWith(5, 5, 20, 20, [](Grid2DAVINRollout &r) { r.setModel("/nonexistent/model.pt"); }),
              ob::PlannerStatus::CRASH);
    // a file that is no model
    const auto junk = std::filesystem::temp_directory_path() / ("avin_rollout_junk_" + std::to_string(::getpid()) + ".pt");
    {
        std::ofstream(junk) << "not a model";
    }
    EXPECT_EQ(solveWith(5, 5, 20, 20, [&](Grid2DAVINRollout &r) { r.setModel(junk.string()); }), ob::PlannerStatus::CRASH);
    std::filesystem::remove(junk);
    // the wrong architecture: an SE(2) model on the 2D grid
    EXPECT_EQ(solveWith(5, 5, 20, 20, [](Grid2DAVINRollout &r) { r.setModel(modelSE2()); }), ob::PlannerStatus::CRASH);
    // invalid queries
    const auto ok = [](Grid2DAVINRollout &r) { r.setModel(model2D()); };
    EXPECT_EQ(solveWith(10, 10, 20, 20, ok), ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(solveWith(5, 5, 10, 10, ok), ob::PlannerStatus::INVALID_GOAL);
    const auto st = solveWith(5, 5, 20, 20, ok);
    EXPECT_TRUE(st == ob::PlannerStatus::EXACT_SOLUTION || st == ob::PlannerStatus::APPROXIMATE_SOLUTION);
    // the planner recovers from a bad model once a good one is set
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.cellState(5, 5), p.cellState(8, 5));
        auto planner = std::make_shared<Grid2DAVINRollout>(ss.getSpaceInformation());
        planner->setModel("/nonexistent/model.pt");
        ss.setPlanner(planner);
        EXPECT_EQ(ss.solve(10.0), ob::PlannerStatus::CRASH);
        ASSERT_TRUE(planner->params().setParam("model", model2D()));
        ss.getProblemDefinition()->clearSolutionPaths();
        EXPECT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
    }

    Grid2DAVINRollout planner(p.spaceInformation());
    EXPECT_EQ(planner.getName(), "Grid2DAVINRollout");
    EXPECT_FALSE(planner.params().hasParam("weight"));
    EXPECT_FALSE(planner.params().hasParam("corner_cutting"));
    EXPECT_FALSE(planner.params().setParam("max_steps", "-1"));
    EXPECT_FALSE(planner.params().setParam("inference_threads", "0"));
    EXPECT_TRUE(planner.params().setParam("max_steps", "77"));
    EXPECT_EQ(planner.getMaxSteps(), 77);
    EXPECT_TRUE(planner.params().setParam("subgoals", "0"));
    EXPECT_FALSE(planner.getSubgoals());
    EXPECT_EQ(planner.getInferenceThreads(), 1);
    const auto &props = planner.getPlannerProgressProperties();
    EXPECT_TRUE(props.count("steps INTEGER"));
    EXPECT_TRUE(props.count("network calls INTEGER"));
    EXPECT_TRUE(props.count("inference time REAL"));
}

TEST(OmplGrid2DAVINRollout, StepLimit)
{
    Grid2DProblem p(openMap64());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.cellState(10, 32), p.cellState(60, 32));
    auto planner = rollout2D(ss.getSpaceInformation());
    ASSERT_TRUE(planner->params().setParam("max_steps", "7"));
    ss.setPlanner(planner);
    ASSERT_EQ(ss.solve(10.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
    EXPECT_EQ(planner->getRolloutOutcome(), "step_limit");
    EXPECT_EQ(planner->getSteps(), 7u);
    EXPECT_EQ(planner->getRollout().size(), 8u);
    expectValidPath(ss.getSpaceInformation(), ss.getSolutionPath());
}

// ---- AVINRollout (SE(2) lattice), with a tiny untrained AVIN-SE2 model ----

namespace
{
    avin::grid::OccupancyGrid se2Map(std::uint64_t seed, int size = 32)
    {
        auto g = avin::grid::generateRandomRectangles(size, avin::grid::RandomRectanglesParams::se2World(size), seed);
        g.setFrame(0.2, 0.0, 0.0);
        return g;
    }

    std::shared_ptr<AVINRollout> rolloutSE2(const ob::SpaceInformationPtr &si, const std::string &model = modelSE2())
    {
        auto p = std::make_shared<AVINRollout>(si);
        EXPECT_TRUE(p->params().setParam("model", model));
        return p;
    }
}  // namespace

TEST(OmplAVINRollout, ContractValidPathsAndApproximateSolutions)
{
    avin::grid::Rng rng(11);
    int runs = 0, approximate = 0;
    std::size_t subgoalSteps = 0;
    std::map<std::string, int> outcomes;
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
    {
        FootprintProblem p(se2Map(seed), avin::grid::Footprint::centauro());
        const auto &env = *p.world()->lattice;
        for (int q = 0; q < 3; ++q)
        {
            avin::planning::LatticePose s{}, t{};
            s = avin_test::randomValidPose(env, rng);
            t = avin_test::randomValidPose(env, rng);
            og::SimpleSetup ss(p.spaceInformation());
            ss.setStartAndGoalStates(p.latticeState(s.ix, s.iy, s.heading), p.latticeState(t.ix, t.iy, t.heading));
            auto planner = rolloutSE2(ss.getSpaceInformation());
            ss.setPlanner(planner);
            const ob::PlannerStatus status = ss.solve(30.0);
            ++runs;
            ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
                << status.asString();
            expectValidPath(ss.getSpaceInformation(), ss.getSolutionPath());
            const std::string outcome = planner->getRolloutOutcome();
            EXPECT_EQ(status == ob::PlannerStatus::EXACT_SOLUTION, outcome == "goal") << outcome;
            approximate += status == ob::PlannerStatus::APPROXIMATE_SOLUTION;
            EXPECT_EQ(status == ob::PlannerStatus::APPROXIMATE_SOLUTION, ss.getProblemDefinition()->hasApproximateSolution());
            // the rollout: one lattice action apart, every applied motion valid on the lattice
            const auto &r = planner->getRollout();
            ASSERT_FALSE(r.empty());
            EXPECT_EQ(r.front(), (data::Pose{s.ix, s.iy, s.heading}));
            const auto actions = data::pathActions(r, data::DatasetKind::SE2, 16);
            for (std::size_t i = 0; i < actions.size(); ++i)
                EXPECT_TRUE(env.motionValid(r[i].x, r[i].y, r[i].h, actions[i]));
            // the solution's lattice part is a prefix of the rollout
            const auto &lp = planner->getLatticePath();
            ASSERT_LE(lp.size(), r.size());
            for (std::size_t i = 0; i < lp.size(); ++i)
                EXPECT_EQ((data::Pose{lp[i].ix, lp[i].iy, lp[i].heading}), r[i]);
            if (outcome == "collision")
            {
                EXPECT_EQ(planner->getSteps(), r.size());  // the rejected action counts as a step
            }
            else if (outcome != "goal")
            {
                EXPECT_EQ(planner->getSteps(), r.size() - 1);
            }
            EXPECT_GE(planner->getNetworkCallsMade(), 1u);
            EXPECT_GT(planner->getInferenceTime(), 0.0);
            ++outcomes[outcome];
            subgoalSteps += planner->getSubgoalSteps();
            // no subgoals while the goal is in the 16-cell window, one per call while it is outside
            std::size_t outside = 0;
            for (std::size_t i = 0; i < planner->getNetworkCallsMade() && i < r.size(); ++i)
                outside += !avin::planning::detail::goalInWindow(r[i], {t.ix, t.iy, t.heading}, 16);
            EXPECT_EQ(planner->getSubgoalSteps(), outside);
        }
    }
    std::cout << "[ rolloutSE2 ] subgoal steps " << subgoalSteps << "; outcomes:";
    for (const auto &[k, v] : outcomes)
        std::cout << " " << k << "=" << v;
    std::cout << std::endl;
    EXPECT_EQ(runs, 9);
    EXPECT_GT(subgoalSteps, 0u);  // goals outside the 16-cell window of the tiny model
    EXPECT_GE(approximate, 1);  // an untrained policy fails somewhere
}

// valid_actions_only (a declared parameter): without subgoals the planner is the data layer's masked
// rollout step for step, and it ends in a collision only at a pose where no action is valid, while the
// same untrained network's pure rollouts collide.
TEST(OmplAVINRollout, ValidActionsOnlyIsTheMaskedRolloutAndNeverPicksAnInvalidMotion)
{
    avin::grid::Rng rng(12);
    const learning::Model model = learning::Model::load(modelSE2());
    learning::Model::setThreads(1);
    int runs = 0, pureCollisions = 0;
    for (std::uint64_t seed = 4; seed <= 6; ++seed)
    {
        FootprintProblem p(se2Map(seed), avin::grid::Footprint::centauro());
        const auto &env = *p.world()->lattice;
        for (int q = 0; q < 4; ++q)
        {
            const auto s = avin_test::randomValidPose(env, rng), t = avin_test::randomValidPose(env, rng);
            data::RolloutTask rt{&p.world()->grid, {s.ix, s.iy, s.heading}, {t.ix, t.iy, t.heading},
                                 4 * (env.width() + env.height()), 0.0};
            data::RolloutOptions ro;
            ro.windowSize = model.config().mapSize;
            ro.maxBatch = 1;
            ro.se2 = true;
            ro.numHeadings = 16;
            ro.motionValid = [&env](const avin::grid::OccupancyGrid &, const data::Pose &x, int a) {
                return env.motionValid(x.x, x.y, x.h, a);
            };
            pureCollisions += data::rollout({rt}, model.policy(), ro)[0].outcome == data::RolloutOutcome::Collision;
            ro.validActionsOnly = true;
            const data::RolloutResult ref = data::rollout({rt}, model.policy(), ro)[0];

            og::SimpleSetup ss(p.spaceInformation());
            ss.setStartAndGoalStates(p.latticeState(s.ix, s.iy, s.heading), p.latticeState(t.ix, t.iy, t.heading));
            auto planner = rolloutSE2(ss.getSpaceInformation());
            ASSERT_TRUE(planner->params().setParam("valid_actions_only", "1"));
            ASSERT_TRUE(planner->params().setParam("subgoals", "0"));
            EXPECT_TRUE(planner->getValidActionsOnly());
            ss.setPlanner(planner);
            const ob::PlannerStatus status = ss.solve(30.0);
            ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
                << status.asString();
            ++runs;
            expectValidPath(ss.getSpaceInformation(), ss.getSolutionPath());
            ASSERT_EQ(planner->getRollout(), ref.path) << "query " << runs;
            EXPECT_EQ(planner->getRolloutOutcome(), referenceOutcome(ref.outcome));
            if (planner->getRolloutOutcome() == "collision")
            {
                const data::Pose &last = planner->getRollout().back();
                for (int a = 0; a < 10; ++a)
                    EXPECT_FALSE(env.motionValid(last.x, last.y, last.h, a));
            }
        }
    }
    EXPECT_EQ(runs, 12);
    EXPECT_GT(pureCollisions, 0);  // the masking had something to remove
}

TEST(OmplAVINRollout, TerminationAfterNChecksAndClear)
{
    FootprintProblem p(avin::grid::OccupancyGrid(48, 48, 0.2), avin::grid::Footprint::centauro());
    og::SimpleSetup ss(p.spaceInformation());
    ss.setStartAndGoalStates(p.latticeState(24, 24, 0), p.latticeState(40, 40, 8));
    auto planner = rolloutSE2(ss.getSpaceInformation());
    ss.setPlanner(planner);
    ss.setup();
    // how long the untrained policy runs on its own (the terminated runs must stop earlier)
    ASSERT_NE(planner->solve(30.0), ob::PlannerStatus::CRASH);
    const std::size_t free = planner->getNetworkCallsMade();
    const auto freeRollout = planner->getRollout();
    ss.getProblemDefinition()->clearSolutionPaths();
    ASSERT_GE(free, 2u) << planner->getRolloutOutcome();
    for (const std::size_t n : {std::size_t{1}, free - 1})
    {
        std::size_t checks = 0;
        const ob::PlannerStatus status =
            planner->solve(ob::PlannerTerminationCondition([&checks, n] { return ++checks > n; }));
        EXPECT_EQ(status, ob::PlannerStatus::APPROXIMATE_SOLUTION);
        EXPECT_EQ(planner->getNetworkCallsMade(), n);
        EXPECT_EQ(planner->getSteps(), n - 1);
        EXPECT_EQ(planner->getRolloutOutcome(), "terminated");
        EXPECT_EQ(checks, n + 1);
        // the same rollout as the free one, cut short
        const auto &r = planner->getRollout();
        ASSERT_EQ(r.size(), n);
        EXPECT_TRUE(std::equal(r.begin(), r.end(), freeRollout.begin()));
        expectValidPath(ss.getSpaceInformation(), *ss.getProblemDefinition()->getSolutionPath()->as<og::PathGeometric>());
        ss.getProblemDefinition()->clearSolutionPaths();
    }
    EXPECT_EQ(planner->solve(ob::PlannerTerminationCondition([] { return true; })), ob::PlannerStatus::TIMEOUT);

    planner->clear();
    EXPECT_EQ(planner->getNetworkCallsMade(), 0u);
    EXPECT_EQ(planner->getSteps(), 0u);
    EXPECT_EQ(planner->getInferenceTime(), 0.0);
    EXPECT_EQ(planner->getExpansions(), 0u);
    EXPECT_TRUE(planner->getRollout().empty());
    EXPECT_TRUE(planner->getLatticePath().empty());
    EXPECT_EQ(planner->getRolloutOutcome(), "none");
    ob::PlannerData pd(ss.getSpaceInformation());
    planner->getPlannerData(pd);
    EXPECT_EQ(pd.numVertices(), 0u);
    ss.getProblemDefinition()->clearSolutionPaths();
    ASSERT_NE(planner->solve(30.0), ob::PlannerStatus::CRASH);
    EXPECT_EQ(planner->getRollout(), freeRollout);
    EXPECT_EQ(planner->getNetworkCallsMade(), free);
    ob::PlannerData pd2(ss.getSpaceInformation());
    planner->getPlannerData(pd2);
    EXPECT_EQ(pd2.numVertices(), ss.getSolutionPath().getStateCount());
    EXPECT_EQ(pd2.properties["network calls INTEGER"], std::to_string(free));
}

TEST(OmplAVINRollout, ExactGoalWhenStartIsGoalAndBadSetups)
{
    FootprintProblem p(avin::grid::OccupancyGrid(32, 32, 0.2), avin::grid::Footprint::centauro());
    auto solveWith = [&](const ob::ScopedState<ob::SE2StateSpace> &s, const ob::ScopedState<ob::SE2StateSpace> &g,
                         const std::function<void(AVINRollout &)> &configure) {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(s, g);
        auto planner = std::make_shared<AVINRollout>(ss.getSpaceInformation());
        configure(*planner);
        ss.setPlanner(planner);
        return ss.solve(10.0);
    };
    const auto a = p.latticeState(8, 8, 0), b = p.latticeState(20, 20, 4);
    EXPECT_EQ(solveWith(a, b, [](AVINRollout &) {}), ob::PlannerStatus::CRASH);  // no model
    EXPECT_EQ(solveWith(a, b, [](AVINRollout &r) { r.setModel("/nonexistent/se2.pt"); }), ob::PlannerStatus::CRASH);
    // a 2D model on the SE(2) lattice: setup fails, solve crashes cleanly
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(a, b);
        auto planner = rolloutSE2(ss.getSpaceInformation(), model2D());
        ss.setPlanner(planner);
        ss.setup();
        EXPECT_EQ(ss.solve(10.0), ob::PlannerStatus::CRASH);
        EXPECT_EQ(planner->getNetworkCallsMade(), 0u);
    }
    // start = goal: exact without a network call
    {
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(a, a);
        auto planner = rolloutSE2(ss.getSpaceInformation());
        ss.setPlanner(planner);
        EXPECT_EQ(ss.solve(10.0), ob::PlannerStatus::EXACT_SOLUTION);
        EXPECT_EQ(planner->getNetworkCallsMade(), 0u);
        EXPECT_EQ(planner->getRolloutOutcome(), "goal");
    }
    // invalid start / goal: outside the map, or the footprint over an obstacle
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    for (int d = -3; d <= 3; ++d)
        for (int e = -3; e <= 3; ++e)
            g.set(16 + d, 16 + e, true);
    FootprintProblem q(g, avin::grid::Footprint::centauro());
    auto solveQ = [&](const ob::ScopedState<ob::SE2StateSpace> &s, const ob::ScopedState<ob::SE2StateSpace> &t) {
        og::SimpleSetup ss(q.spaceInformation());
        ss.setStartAndGoalStates(s, t);
        ss.setPlanner(rolloutSE2(ss.getSpaceInformation()));
        return ss.solve(10.0);
    };
    EXPECT_EQ(solveQ(q.latticeState(16, 16, 0), q.latticeState(5, 5, 0)), ob::PlannerStatus::INVALID_START);
    EXPECT_EQ(solveQ(q.latticeState(5, 5, 0), q.latticeState(16, 16, 0)), ob::PlannerStatus::INVALID_GOAL);
    EXPECT_EQ(solveQ(q.state(-1.0, 3.0, 0.0), q.latticeState(5, 5, 0)), ob::PlannerStatus::INVALID_START);

    AVINRollout planner(p.spaceInformation());
    EXPECT_EQ(planner.getName(), "AVINRollout");
    EXPECT_FALSE(planner.params().hasParam("heuristic"));
    EXPECT_FALSE(planner.params().hasParam("weight"));
    EXPECT_FALSE(planner.params().setParam("max_steps", "-3"));
    EXPECT_FALSE(planner.params().setParam("inference_threads", "1000"));
    EXPECT_TRUE(planner.params().setParam("inference_threads", "2"));
    EXPECT_EQ(planner.getInferenceThreads(), 2);
    EXPECT_TRUE(planner.params().setParam("subgoals", "false"));
    EXPECT_FALSE(planner.getSubgoals());
    const auto &props = planner.getPlannerProgressProperties();
    EXPECT_TRUE(props.count("steps INTEGER"));
    EXPECT_TRUE(props.count("network calls INTEGER"));
    EXPECT_TRUE(props.count("inference time REAL"));
}

// The Planner contract for the 2D grid planners (Grid2DAStar, Grid2DAVINRollout): invalid start/goal,
// CRASH on exceptions inside solve(), an already-true termination condition, clear().
TEST(OmplGrid2DPlanners, EveryPlannerKeepsTheContract)
{
    avin::grid::OccupancyGrid g(32, 32, 0.5);
    g.set(10, 10, true);
    Grid2DProblem p(g);
    using Make = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr &)>;
    const std::vector<std::pair<std::string, Make>> variants = {
        {"Grid2DAStar", [&](const ob::SpaceInformationPtr &si) { return ob::PlannerPtr(std::make_shared<avin::planning::Grid2DAStar>(si, p.grid())); }},
        {"Grid2DAVINRollout",
         [&](const ob::SpaceInformationPtr &si) {
             auto r = std::make_shared<Grid2DAVINRollout>(si, p.grid());
             EXPECT_TRUE(r->params().setParam("model", model2D()));
             return ob::PlannerPtr(r);
         }},
    };
    for (const auto &[name, make] : variants)
    {
        SCOPED_TRACE(name);
        auto solveOnce = [&](int x0, int y0, int x1, int y1, const ob::PlannerTerminationCondition &ptc) {
            og::SimpleSetup ss(p.spaceInformation());
            ss.setStartAndGoalStates(p.cellState(x0, y0), p.cellState(x1, y1));
            ss.setPlanner(make(ss.getSpaceInformation()));
            ss.setup();
            return ob::PlannerStatus::StatusType(ss.getPlanner()->solve(ptc));
        };
        const auto plenty = ob::timedPlannerTerminationCondition(60.0);
        EXPECT_EQ(solveOnce(10, 10, 20, 20, plenty), ob::PlannerStatus::INVALID_START);
        EXPECT_EQ(solveOnce(5, 5, 10, 10, plenty), ob::PlannerStatus::INVALID_GOAL);
        const auto st = solveOnce(5, 5, 20, 20, ob::plannerAlwaysTerminatingCondition());
        EXPECT_TRUE(st == ob::PlannerStatus::TIMEOUT || st == ob::PlannerStatus::APPROXIMATE_SOLUTION) << st;
        // (the grid planners check motions on the grid; the checker sees the start and the goal)
        for (int after : {0, 1})
        {
            auto si = std::make_shared<ob::SpaceInformation>(p.spaceInformation()->getStateSpace());
            si->setStateValidityChecker(std::make_shared<avin_test::ThrowingChecker>(si, after));
            si->setup();
            auto pdef = std::make_shared<ob::ProblemDefinition>(si);
            ob::ScopedState<> s(si->getStateSpace()), t(si->getStateSpace());
            s = p.cellState(5, 5).reals();
            t = p.cellState(20, 20).reals();
            pdef->setStartAndGoalStates(s, t);
            auto planner = make(si);
            planner->setProblemDefinition(pdef);
            planner->setup();
            EXPECT_EQ(ob::PlannerStatus::StatusType(planner->solve(plenty)), ob::PlannerStatus::CRASH) << after;
        }
        og::SimpleSetup ss(p.spaceInformation());
        ss.setStartAndGoalStates(p.cellState(5, 5), p.cellState(20, 20));
        ss.setPlanner(make(ss.getSpaceInformation()));
        const auto first = ob::PlannerStatus::StatusType(ss.solve(60.0));
        ASSERT_TRUE(first == ob::PlannerStatus::EXACT_SOLUTION || first == ob::PlannerStatus::APPROXIMATE_SOLUTION);
        const auto states = ss.getSolutionPath().getStateCount();
        ss.getPlanner()->clear();
        ss.getProblemDefinition()->clearSolutionPaths();
        EXPECT_EQ(ob::PlannerStatus::StatusType(ss.solve(60.0)), first);
        EXPECT_EQ(ss.getSolutionPath().getStateCount(), states);
    }
}
