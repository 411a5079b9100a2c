#include "avin/data/rollout.h"

#include <algorithm>
#include <unordered_set>

#include "avin/grid/error.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

namespace avin::data
{
    void WindowBatch::resize(int windowSize, int batchSize)
    {
        size = windowSize;
        batch = batchSize;
        const std::size_t n = static_cast<std::size_t>(windowSize) * windowSize * batchSize;
        occupancy.assign(n, 0.0f);
        goal.assign(n, 0.0f);
        heading.assign(static_cast<std::size_t>(batchSize), 0);
        allowed.clear();
    }

    void fillWindow(const grid::OccupancyGrid &map, const Pose &robot, const Pose &goal, bool se2, WindowBatch &out, int b)
    {
        const int S = out.size, half = S / 2;
        float *occ = out.occupancyAt(b);
        float *g = out.goalAt(b);
        const int x0 = robot.x - half, y0 = robot.y - half;
        const auto &cells = map.data();
        const int W = map.width(), H = map.height();
        for (int r = 0; r < S; ++r)
        {
            const int y = y0 + r;
            float *row = occ + static_cast<std::size_t>(r) * S;
            if (y < 0 || y >= H)
            {
                std::fill(row, row + S, 1.0f);
                continue;
            }
            const std::uint8_t *src = cells.data() + static_cast<std::size_t>(y) * W;
            for (int c = 0; c < S; ++c)
            {
                const int x = x0 + c;
                row[c] = (x < 0 || x >= W || src[x]) ? 1.0f : 0.0f;
            }
        }
        std::fill(g, g + static_cast<std::size_t>(S) * S, 0.0f);
        if (goalInWindow(robot, goal, S))
            g[static_cast<std::size_t>(goal.y - y0) * S + (goal.x - x0)] = se2 ? static_cast<float>(goal.h + 1) : 1.0f;
        out.heading[static_cast<std::size_t>(b)] = robot.h;
    }

    bool goalInWindow(const Pose &robot, const Pose &goal, int windowSize)
    {
        const int half = windowSize / 2, c = goal.x - (robot.x - half), r = goal.y - (robot.y - half);
        return c >= 0 && c < windowSize && r >= 0 && r < windowSize;  // fillWindow's goal cell test
    }

    GoalVisibility goalVisibility(const Dataset &ds, int windowSize)
    {
        if (windowSize < 1)
            throw InputError("--window", "", "must be >= 1, got " + std::to_string(windowSize));
        GoalVisibility v;
        std::size_t atStart = 0, along = 0;
        for (const auto &e : ds.environments)
            for (const auto &t : e.tasks)
            {
                ++v.tasks;
                atStart += goalInWindow(t.path.front(), t.goal, windowSize);
                bool all = true;
                for (const auto &p : t.path)
                    all = all && goalInWindow(p, t.goal, windowSize);
                along += all;
            }
        if (v.tasks)
        {
            v.atStart = static_cast<double>(atStart) / v.tasks;
            v.alongExpertPath = static_cast<double>(along) / v.tasks;
        }
        return v;
    }

    const char *outcomeName(RolloutOutcome o)
    {
        switch (o)
        {
            case RolloutOutcome::Success:
                return "success";
            case RolloutOutcome::Collision:
                return "collision";
            case RolloutOutcome::StepLimit:
                return "step_limit";
            case RolloutOutcome::Oscillation:
                return "oscillation";
        }
        return "?";
    }

    Pose applyAction(const Pose &p, int a, bool se2, int numHeadings)
    {
        if (se2 && a >= search::NUM_MOVES_2D)
        {
            const int d = a == search::ACTION_TURN_LEFT ? 1 : -1;
            return Pose{p.x, p.y, (p.h + d + numHeadings) % numHeadings};
        }
        return Pose{p.x + search::MOVE_DX[a], p.y + search::MOVE_DY[a], p.h};
    }

    namespace
    {
        /// The expert's move rule (search::moveValid2D) on the map itself: cells outside it are occupied.
        bool moveValid2D(const grid::OccupancyGrid &m, const Pose &p, int a, bool cornerCutting)
        {
            return search::moveValid2D([&m](int x, int y) { return m.occupied(x, y); }, p.x, p.y, a, cornerCutting);
        }
    }  // namespace

    bool actionValid(const grid::OccupancyGrid &map, const Pose &robot, int action, const RolloutOptions &opt)
    {
        if (opt.se2 && !opt.motionValid)
            throw Error("actionValid: SE(2) needs a motion validity check");
        return opt.se2 ? opt.motionValid(map, robot, action) : moveValid2D(map, robot, action, opt.cornerCutting);
    }

    void allowValidActions(const grid::OccupancyGrid &map, const Pose &robot, const RolloutOptions &opt,
                           WindowBatch &out, int b)
    {
        const int numActions = opt.se2 ? search::NUM_ACTIONS_SE2 : search::NUM_MOVES_2D;
        out.allowed.resize(static_cast<std::size_t>(out.batch) * numActions, 1);
        for (int a = 0; a < numActions; ++a)
            out.allowed[static_cast<std::size_t>(b) * numActions + a] = actionValid(map, robot, a, opt);
    }

    std::vector<RolloutResult> rollout(const std::vector<RolloutTask> &tasks, const BatchPolicy &policy,
                                       const RolloutOptions &opt)
    {
        if (opt.se2 && !opt.motionValid)
            throw Error("rollout: SE(2) rollouts need a motion validity check");
        const int numActions = opt.se2 ? search::NUM_ACTIONS_SE2 : search::NUM_MOVES_2D;
        std::vector<RolloutResult> results(tasks.size());
        std::vector<std::unordered_set<long long>> visited(tasks.size());
        auto key = [&](const Pose &p) { return (static_cast<long long>(p.y) * 100003 + p.x) * 512 + p.h; };
        std::vector<std::size_t> active;
        for (std::size_t i = 0; i < tasks.size(); ++i)
        {
            results[i].path.push_back(tasks[i].start);
            visited[i].insert(key(tasks[i].start));
            if (tasks[i].start == tasks[i].goal)
                results[i].outcome = RolloutOutcome::Success;
            else
                active.push_back(i);
        }
        WindowBatch batch;
        std::vector<int> actions;
        while (!active.empty())
        {
            std::vector<std::size_t> stillActive;
            for (std::size_t begin = 0; begin < active.size(); begin += static_cast<std::size_t>(opt.maxBatch))
            {
                const std::size_t end = std::min(active.size(), begin + static_cast<std::size_t>(opt.maxBatch));
                const int B = static_cast<int>(end - begin);
                if (batch.batch != B || batch.size != opt.windowSize)
                    batch.resize(opt.windowSize, B);
                for (int b = 0; b < B; ++b)
                {
                    const std::size_t i = active[begin + static_cast<std::size_t>(b)];
                    fillWindow(*tasks[i].map, results[i].path.back(), tasks[i].goal, opt.se2, batch, b);
                    if (opt.validActionsOnly)
                        allowValidActions(*tasks[i].map, results[i].path.back(), opt, batch, b);
                }
                actions.assign(static_cast<std::size_t>(B), -1);
                policy(batch, actions);
                for (int b = 0; b < B; ++b)
                {
                    const std::size_t i = active[begin + static_cast<std::size_t>(b)];
                    RolloutResult &res = results[i];
                    const RolloutTask &t = tasks[i];
                    const int a = actions[static_cast<std::size_t>(b)];
                    if (a < 0 || a >= numActions)
                        throw Error("rollout: policy returned action " + std::to_string(a) + " outside 0.." +
                                    std::to_string(numActions - 1));
                    const Pose cur = res.path.back();
                    const bool ok = actionValid(*t.map, cur, a, opt);
                    ++res.steps;
                    if (!ok)
                    {
                        res.outcome = RolloutOutcome::Collision;
                        res.refusedAction = a;
                        continue;
                    }
                    const Pose next = applyAction(cur, a, opt.se2, opt.numHeadings);
                    res.path.push_back(next);
                    res.cost += a < search::NUM_MOVES_2D ? search::moveCost2D(a) : opt.turnCost;
                    if (next == t.goal)
                    {
                        res.outcome = res.steps <= t.maxSteps ? RolloutOutcome::Success : RolloutOutcome::StepLimit;
                        continue;
                    }
                    if (res.steps >= t.maxSteps)
                    {
                        res.outcome = RolloutOutcome::StepLimit;
                        continue;
                    }
                    if (!visited[i].insert(key(next)).second)
                    {
                        res.outcome = RolloutOutcome::Oscillation;
                        continue;
                    }
                    stillActive.push_back(i);
                }
            }
            active.swap(stillActive);
        }
        return results;
    }
}  // namespace avin::data
