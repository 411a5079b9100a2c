#include <gtest/gtest.h>

#include "avin/data/dataset.h"
#include "avin/data/rollout.h"
#include "avin/grid/error.h"
#include "avin/search/grid2d.h"

using namespace avin;
using namespace avin::data;

TEST(Rollout, WindowIsRobotCentredAndOutsideIsObstacle)
{
    auto map = grid::OccupancyGrid::fromAscii(
        "....\n"
        "....\n"
        ".#..\n"
        "...#\n");
    WindowBatch w;
    w.resize(4, 1);
    fillWindow(map, Pose{0, 0, 0}, Pose{1, 1, 0}, false, w, 0);
    // Robot at window cell (2, 2): window (r, c) shows world (c - 2, r - 2).
    const float *o = w.occupancyAt(0);
    EXPECT_EQ(o[2 * 4 + 2], 0.0f);           // the robot's cell (0,0)
    EXPECT_EQ(o[0 * 4 + 0], 1.0f);           // world (-2,-2): outside
    EXPECT_EQ(o[3 * 4 + 3], 1.0f);           // world (1, 1): the '#'
    EXPECT_EQ(o[2 * 4 + 3], 0.0f);           // world (1, 0)
    EXPECT_EQ(w.goalAt(0)[3 * 4 + 3], 1.0f);  // goal (1,1)
    float goalSum = 0;
    for (int i = 0; i < 16; ++i)
        goalSum += w.goalAt(0)[i];
    EXPECT_EQ(goalSum, 1.0f);
    // A goal outside the window leaves the goal map empty.
    fillWindow(map, Pose{0, 0, 0}, Pose{3, 3, 0}, false, w, 0);
    goalSum = 0;
    for (int i = 0; i < 16; ++i)
        goalSum += w.goalAt(0)[i];
    EXPECT_EQ(goalSum, 0.0f);
    // SE(2): the goal cell carries heading + 1.
    fillWindow(map, Pose{0, 0, 0}, Pose{1, 0, 5}, true, w, 0);
    EXPECT_EQ(w.goalAt(0)[2 * 4 + 3], 6.0f);
}

TEST(Rollout, ExpertPolicySucceedsEverywhereWithOptimalCost)
{
    GenerateOptions g;
    g.size = 16;
    g.numEnvironments = 10;
    g.threads = 1;
    const auto ds = generateDataset(g);
    std::vector<RolloutTask> tasks;
    std::vector<std::vector<double>> fields;
    for (const auto &e : ds.environments)
        for (const auto &t : e.tasks)
        {
            RolloutTask r{&e.map, e.start, t.goal, 2 * static_cast<int>(t.path.size() - 1), t.cost};
            tasks.push_back(r);
        }
    // The expert: greedy descent of the exact cost-to-go field (recomputed from the window's goal).
    const BatchPolicy expert = [&](WindowBatch &w, std::vector<int> &actions) {
        for (int b = 0; b < w.batch; ++b)
        {
            // Rebuild the task from the window: find the goal cell and the occupancy around the robot.
            const int S = w.size;
            grid::OccupancyGrid local(S, S);
            int gx = -1, gy = -1;
            for (int r = 0; r < S; ++r)
                for (int c = 0; c < S; ++c)
                {
                    local.set(c, r, w.occupancyAt(b)[r * S + c] > 0.5f);
                    if (w.goalAt(b)[r * S + c] > 0.5f)
                        gx = c, gy = r;
                }
            ASSERT_GE(gx, 0);
            const search::Grid2DEnvironment env(local);
            const auto f = search::costToGoField2D(env, gx, gy);
            int best = 0;
            double bestV = 1e18;
            for (int a = 0; a < 8; ++a)
            {
                const int nx = S / 2 + search::MOVE_DX[a], ny = S / 2 + search::MOVE_DY[a];
                if (!env.moveValid(S / 2, S / 2, a))
                    continue;
                const double v = search::moveCost2D(a) + f[ny * S + nx];
                if (v < bestV - 1e-12)
                    bestV = v, best = a;
            }
            actions[b] = best;
        }
    };
    RolloutOptions o;
    o.windowSize = 32;  // a window twice the map: the whole world and the goal are always visible
    const auto res = rollout(tasks, expert, o);
    for (std::size_t i = 0; i < res.size(); ++i)
    {
        ASSERT_TRUE(res[i].success()) << "task " << i << ": " << outcomeName(res[i].outcome);
        EXPECT_NEAR(res[i].cost, tasks[i].optimalCost, 1e-9);
    }
}

TEST(Rollout, GoalVisibilityCountsTasksWhoseGoalStaysInTheWindow)
{
    // fillWindow's rule: the goal is in the window iff its cell lands in [0, S)^2 around the robot.
    EXPECT_TRUE(goalInWindow(Pose{10, 10, 0}, Pose{13, 6, 0}, 8));   // offsets (+3, -4): cells (7, 0)
    EXPECT_FALSE(goalInWindow(Pose{10, 10, 0}, Pose{14, 10, 0}, 8));  // +4 is cell 8: outside
    EXPECT_FALSE(goalInWindow(Pose{10, 10, 0}, Pose{10, 5, 0}, 8));   // -5 is cell -1
    WindowBatch w;
    w.resize(8, 1);
    const auto empty = grid::OccupancyGrid::fromAscii(std::string(20, '.') + "\n");
    fillWindow(empty, Pose{10, 0, 0}, Pose{13, 0, 0}, false, w, 0);
    EXPECT_EQ(w.goalAt(0)[4 * 8 + 7], 1.0f);
    // Two tasks from (4, 0) on a 1 x 12 corridor: a goal 3 cells away stays visible in a 8-window;
    // one whose path first runs 6 cells away from it does not (visible at the start only).
    Dataset ds;
    Environment e;
    e.map = grid::OccupancyGrid::fromAscii(std::string(12, '.') + "\n");
    e.start = Pose{4, 0, 0};
    Task near, far;
    near.goal = Pose{7, 0, 0};
    near.path = {Pose{4, 0, 0}, Pose{5, 0, 0}, Pose{6, 0, 0}, Pose{7, 0, 0}};
    far.goal = Pose{1, 0, 0};
    far.path = {Pose{4, 0, 0}, Pose{5, 0, 0}, Pose{6, 0, 0}, Pose{5, 0, 0}, Pose{4, 0, 0}, Pose{3, 0, 0}, Pose{2, 0, 0}, Pose{1, 0, 0}};
    e.tasks = {near, far};
    ds.environments.push_back(e);
    const auto v = goalVisibility(ds, 8);
    EXPECT_EQ(v.tasks, 2u);
    EXPECT_DOUBLE_EQ(v.atStart, 1.0);
    EXPECT_DOUBLE_EQ(v.alongExpertPath, 0.5);  // at (6, 0) the goal (1, 0) is 5 cells left: outside
    EXPECT_THROW(goalVisibility(ds, 0), avin::InputError);
}

TEST(Rollout, CollisionOscillationAndStepLimitEndARollout)
{
    auto map = grid::OccupancyGrid::fromAscii(
        ".....\n"
        ".....\n"
        "..#..\n"
        ".....\n"
        ".....\n");
    RolloutOptions o;
    o.windowSize = 8;
    auto constant = [](int a) { return [a](WindowBatch &w, std::vector<int> &acts) { acts.assign(w.batch, a); }; };
    // East from (1,2) runs into the obstacle at (2,2).
    auto r = rollout({{&map, Pose{1, 2, 0}, Pose{4, 4, 0}, 10, 4}}, constant(0), o);
    EXPECT_EQ(r[0].outcome, RolloutOutcome::Collision);
    EXPECT_EQ(r[0].refusedAction, 0);              // the refused action, from the last pose reached
    EXPECT_EQ(r[0].path.back(), (Pose{1, 2, 0}));
    // Leaving the map is a collision too.
    r = rollout({{&map, Pose{4, 0, 0}, Pose{0, 4, 0}, 10, 4}}, constant(0), o);
    EXPECT_EQ(r[0].outcome, RolloutOutcome::Collision);
    // Cutting a corner: the diagonal target is free but one orthogonal neighbour is not.
    auto corner = grid::OccupancyGrid::fromAscii(
        "...\n"
        "#..\n"
        "...\n");
    r = rollout({{&corner, Pose{0, 0, 0}, Pose{2, 2, 0}, 10, 3}}, constant(1), o);  // NE from (0,0): (0,1) is '#'
    EXPECT_EQ(r[0].outcome, RolloutOutcome::Collision);
    EXPECT_EQ(r[0].refusedAction, 1);
    // ... which a corner-cutting world allows (the target cell is free); the target must still be free.
    o.cornerCutting = true;
    r = rollout({{&corner, Pose{0, 0, 0}, Pose{2, 2, 0}, 10, 3}}, constant(1), o);
    EXPECT_EQ(r[0].outcome, RolloutOutcome::Success);
    EXPECT_EQ(r[0].steps, 2);
    r = rollout({{&map, Pose{1, 1, 0}, Pose{4, 4, 0}, 10, 4}}, constant(1), o);  // NE from (1,1) onto the '#'
    EXPECT_EQ(r[0].outcome, RolloutOutcome::Collision);
    o.cornerCutting = false;
    // Alternating E/W oscillates.
    int flip = 0;
    BatchPolicy osc = [&](WindowBatch &w, std::vector<int> &acts) { acts.assign(w.batch, (flip++ % 2) ? 4 : 0); };
    r = rollout({{&map, Pose{0, 0, 0}, Pose{4, 4, 0}, 10, 4}}, osc, o);
    EXPECT_EQ(r[0].outcome, RolloutOutcome::Oscillation);
    // North from (0,0) towards (0,4) with a limit of 3 steps.
    r = rollout({{&map, Pose{0, 0, 0}, Pose{0, 4, 0}, 3, 4}}, constant(2), o);
    EXPECT_EQ(r[0].outcome, RolloutOutcome::StepLimit);
    r = rollout({{&map, Pose{0, 0, 0}, Pose{0, 4, 0}, 4, 4}}, constant(2), o);
    EXPECT_EQ(r[0].outcome, RolloutOutcome::Success);
    EXPECT_EQ(r[0].path.size(), 5u);
    EXPECT_EQ(r[0].refusedAction, -1);
    // A policy answering an impossible action is an error, not a silent wrong result.
    EXPECT_THROW(rollout({{&map, Pose{0, 0, 0}, Pose{0, 4, 0}, 4, 4}}, constant(9), o), avin::Error);
}

// Valid-action masking: every policy call gets, per window, exactly the actions whose move from the
// robot's pose is valid (grid rule, corner cutting included); a policy that honours the mask never
// collides, and the unmasked rollout of the same policy does.
TEST(Rollout, ValidActionMaskHoldsExactlyTheValidMovesOfEachPose)
{
    auto map = grid::OccupancyGrid::fromAscii(
        "......\n"
        ".##...\n"
        "...#..\n"
        ".#....\n"
        "......\n");
    for (const bool cornerCutting : {false, true})
    {
        RolloutOptions o;
        o.windowSize = 8;
        o.cornerCutting = cornerCutting;
        std::vector<std::vector<std::uint8_t>> seen;  // the mask of each call (batch 1)
        // Prefers east, then the lowest-numbered allowed action.
        BatchPolicy firstAllowed = [&](WindowBatch &w, std::vector<int> &acts) {
            acts.assign(static_cast<std::size_t>(w.batch), 0);
            if (w.allowed.empty())
                return;
            ASSERT_EQ(w.allowed.size(), static_cast<std::size_t>(w.batch) * search::NUM_MOVES_2D);
            seen.push_back(w.allowed);
            for (int a = 0; a < search::NUM_MOVES_2D; ++a)
                if (w.allowed[static_cast<std::size_t>(a)])
                {
                    acts[0] = a;
                    break;
                }
        };
        const RolloutTask task{&map, Pose{0, 2, 0}, Pose{5, 0, 0}, 20, 6};
        const auto pure = rollout({task}, firstAllowed, o);
        EXPECT_EQ(pure[0].outcome, RolloutOutcome::Collision);  // east from (0,2) ... into (3,2)
        EXPECT_TRUE(seen.empty());                              // no mask unless asked for
        o.validActionsOnly = true;
        const auto masked = rollout({task}, firstAllowed, o)[0];
        EXPECT_NE(masked.outcome, RolloutOutcome::Collision);
        ASSERT_EQ(seen.size(), static_cast<std::size_t>(masked.steps));
        for (std::size_t k = 0; k < seen.size(); ++k)
            for (int a = 0; a < search::NUM_MOVES_2D; ++a)
            {
                const Pose &p = masked.path[k];
                EXPECT_EQ(seen[k][static_cast<std::size_t>(a)] != 0,
                          search::moveValid2D([&](int x, int y) { return map.occupied(x, y); }, p.x, p.y, a, cornerCutting))
                    << "pose (" << p.x << ", " << p.y << ") action " << a << " corner cutting " << cornerCutting;
            }
    }
    // A window batch resized for the next call starts unmasked.
    WindowBatch w;
    w.resize(8, 2);
    w.allowed.assign(16, 1);
    w.resize(8, 1);
    EXPECT_TRUE(w.allowed.empty());
}
