#include "rollout_core.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_set>

#include "avin/grid/error.h"
#include "avin/learning/model.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

#include <ompl/util/Console.h>

namespace avin::planning::detail
{
    const char *rolloutStopName(RolloutStop stop)
    {
        switch (stop)
        {
            case RolloutStop::None:
                return "none";
            case RolloutStop::Goal:
                return "goal";
            case RolloutStop::Collision:
                return "collision";
            case RolloutStop::StepLimit:
                return "step_limit";
            case RolloutStop::Oscillation:
                return "oscillation";
            case RolloutStop::Stalled:
                return "stalled";
            case RolloutStop::Terminated:
                return "terminated";
        }
        return "?";
    }

    bool selectSubgoal(const std::vector<double> &costToGo, int width, int height, const data::Pose &robot,
                       int windowSize, int &x, int &y)
    {
        const int half = windowSize / 2;
        double best = std::numeric_limits<double>::infinity();
        bool found = false;
        for (int r = 0; r < windowSize; ++r)
        {
            const int wy = robot.y - half + r;
            if (wy < 0 || wy >= height)
                continue;
            for (int c = 0; c < windowSize; ++c)
            {
                const int wx = robot.x - half + c;
                if (wx < 0 || wx >= width)
                    continue;
                const double v = costToGo[static_cast<std::size_t>(wy) * width + wx];
                if (v < best)  // finite only (infinity never beats the initial infinity)
                {
                    best = v;
                    x = wx;
                    y = wy;
                    found = true;
                }
            }
        }
        return found;
    }

    RolloutTrace runRollout(const learning::Model &model, const RolloutQuery &q, const RolloutCounters &counters)
    {
        if (q.map == nullptr || !q.motionValid)
            throw Error("rollout planner: internal error: a rollout needs a map and a motion check");
        const int S = model.config().mapSize;
        const int numActions = q.se2 ? search::NUM_ACTIONS_SE2 : search::NUM_MOVES_2D;
        const int W = q.map->width(), H = q.map->height();
        if (q.costToGo != nullptr && q.costToGo->size() != static_cast<std::size_t>(W) * H)
            throw Error("rollout planner: internal error: the cost-to-go field does not match the map");
        const int nh = std::max(1, q.numHeadings);
        auto key = [&](const data::Pose &p) {
            return (static_cast<long long>(p.y) * W + p.x) * nh + p.h;
        };

        RolloutTrace trace;
        trace.poses.push_back(q.start);
        if (q.start == q.goal)
        {
            trace.stop = RolloutStop::Goal;
            return trace;
        }
        std::unordered_set<long long> visited{key(q.start)};
        data::WindowBatch window;
        window.resize(S, 1);
        std::vector<int> actions;
        int steps = 0;
        const bool watchProgress = q.progress && q.stallSteps > 0;
        double bestProgress = watchProgress ? q.progress(q.start) : 0.0;
        int sinceBest = 0;
        while (true)
        {
            const data::Pose cur = trace.poses.back();
            data::Pose shown = q.goal;
            if (q.costToGo != nullptr && !goalInWindow(cur, q.goal, S))
            {
                int sx = 0, sy = 0;
                if (selectSubgoal(*q.costToGo, W, H, cur, S, sx, sy))
                {
                    shown = {sx, sy, q.se2 ? (q.subgoalHeading ? q.subgoalHeading(sx, sy) : q.goal.h) : 0};
                    if (counters.subgoalSteps != nullptr)
                        counters.subgoalSteps->fetch_add(1, std::memory_order_relaxed);
                }
            }
            data::fillWindow(*q.map, cur, shown, q.se2, window, 0);
            if (q.validActionsOnly)
            {
                window.allowed.resize(static_cast<std::size_t>(numActions));
                for (int a = 0; a < numActions; ++a)
                    window.allowed[static_cast<std::size_t>(a)] = q.motionValid(cur, a);
            }
            const auto t0 = std::chrono::steady_clock::now();
            model.act(window, actions);
            const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (counters.inferenceTime != nullptr)
                counters.inferenceTime->store(counters.inferenceTime->load(std::memory_order_relaxed) + dt,
                                              std::memory_order_relaxed);
            if (counters.networkCalls != nullptr)
                counters.networkCalls->fetch_add(1, std::memory_order_relaxed);
            if (q.stop && q.stop())
            {
                trace.stop = RolloutStop::Terminated;
                break;
            }
            if (actions.size() != 1)
                throw Error("rollout planner: the network returned " + std::to_string(actions.size()) +
                            " actions for one window");
            const int a = actions[0];
            if (a < 0 || a >= numActions)
                throw Error("rollout planner: the network chose action " + std::to_string(a) + " outside 0.." +
                            std::to_string(numActions - 1));
            ++steps;
            if (counters.steps != nullptr)
                counters.steps->store(static_cast<std::size_t>(steps), std::memory_order_relaxed);
            if (!q.motionValid(cur, a))
            {
                trace.stop = RolloutStop::Collision;
                trace.rejectedAction = a;
                break;
            }
            const data::Pose next = data::applyAction(cur, a, q.se2, nh);
            trace.poses.push_back(next);
            trace.actions.push_back(a);
            if (next == q.goal)
            {
                trace.stop = RolloutStop::Goal;
                break;
            }
            if (steps >= q.maxSteps)
            {
                trace.stop = RolloutStop::StepLimit;
                break;
            }
            // The window (and so the action) depends only on the pose: the field and the goal are
            // fixed for the query and the policy is deterministic, so a revisit repeats forever.
            if (!visited.insert(key(next)).second)
            {
                trace.stop = RolloutStop::Oscillation;
                break;
            }
            if (watchProgress)
            {
                const double p = q.progress(next);
                if (p < bestProgress)
                {
                    bestProgress = p;
                    sinceBest = 0;
                }
                else if (++sinceBest >= q.stallSteps)
                {
                    trace.stop = RolloutStop::Stalled;
                    break;
                }
            }
        }
        return trace;
    }

    std::shared_ptr<const learning::Model> loadRolloutModel(const std::string &planner, const std::string &path,
                                                            bool se2)
    {
        if (path.empty())
            throw std::runtime_error(std::string("no model file (parameter model): ") +
                                     (se2 ? "an AVIN-SE2 network is needed" : "an AVIN-2D, VIN or HVIN network is needed"));
        auto model = std::make_shared<const learning::Model>(learning::Model::load(path));
        const learning::NetworkConfig &c = model->config();
        if (se2 && !c.isSE2())
            throw std::runtime_error("model " + path + " is a " + learning::archName(c.arch) + " network (2D windows, " +
                                     std::to_string(c.numActions) + " actions): " + planner +
                                     " plans on the SE(2) lattice and needs an AVIN-SE2 model (use Grid2DAVINRollout "
                                     "for 2D models)");
        if (!se2 && c.isSE2())
            throw std::runtime_error("model " + path + " is an AVIN-SE2 network: " + planner +
                                     " plans on the 2D grid and needs an AVIN-2D, VIN or HVIN model (use AVINRollout "
                                     "for SE(2) models)");
        const int expected = se2 ? search::NUM_ACTIONS_SE2 : search::NUM_MOVES_2D;
        if (c.numActions != expected)
            throw std::runtime_error("model " + path + " has " + std::to_string(c.numActions) + " actions, " + planner +
                                     " needs " + std::to_string(expected));
        return model;
    }

    void checkLatticeModel(const std::string &planner, const std::string &path, const learning::Model &model,
                           const search::SE2LatticeEnvironment &env, double cellSize)
    {
        const learning::NetworkConfig &c = model.config();
        const int nh = env.numHeadings();
        if (c.numOrientations != nh)
            throw std::runtime_error("model " + path + " has " + std::to_string(c.numOrientations) +
                                     " orientations, the lattice " + std::to_string(nh) + " headings");
        if (std::abs(c.resolution - cellSize) > 1e-9 * c.resolution)
            OMPL_WARN("%s: the model was built for %g m cells, the lattice has %g m cells: its footprint "
                      "transform does not match the robot",
                      planner.c_str(), c.resolution, cellSize);
    }

    int defaultMaxSteps(int width, int height)
    {
        return std::max(1, 4 * (width + height));
    }

    void checkMaxSteps(const std::string &planner, int maxSteps)
    {
        if (maxSteps < 0)
            throw std::invalid_argument(planner + ": max_steps must be >= 0 (0 = 4 x (map width + height)), got " +
                                        std::to_string(maxSteps));
    }

    void checkInferenceThreads(const std::string &planner, int threads)
    {
        if (threads < 1 || threads > 256)
            throw std::invalid_argument(planner + ": inference_threads must be in 1..256, got " +
                                        std::to_string(threads));
    }

    RolloutTrace runLatticeRollout(const learning::Model &model, const search::SE2LatticeEnvironment &env,
                                   const grid::OccupancyGrid &windowMap, int startId, int goalX, int goalY,
                                   int goalHeading, int maxSteps, bool subgoals, std::function<bool()> stop,
                                   const RolloutCounters &counters, double &fieldSeconds,
                                   std::function<double(const data::Pose &)> progress, int stallSteps,
                                   bool validActionsOnly)
    {
        // One 2D cost-to-go field per query (the subgoals'), over the any-heading-free cells.
        const auto t0 = std::chrono::steady_clock::now();
        std::unique_ptr<search::SE2Heuristic> field;
        if (subgoals)
            field = std::make_unique<search::SE2Heuristic>(env, goalX, goalY, goalHeading,
                                                           search::SE2Heuristic::Kind::Dijkstra2D);
        fieldSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

        RolloutQuery rq;
        rq.map = &windowMap;
        rq.start = {env.cellX(startId), env.cellY(startId), env.heading(startId)};
        rq.goal = {goalX, goalY, goalHeading};
        rq.se2 = true;
        rq.numHeadings = env.numHeadings();
        rq.maxSteps = maxSteps;
        rq.costToGo = field ? &field->field() : nullptr;
        const int nh = env.numHeadings();
        rq.subgoalHeading = [&env, nh, goalHeading](int x, int y) {
            // The valid heading nearest to the goal heading (the counter-clockwise one on a tie).
            for (int d = 0; d <= nh / 2; ++d)
                for (const int h : {goalHeading + d, goalHeading - d})
                {
                    const int k = ((h % nh) + nh) % nh;
                    if (env.poseValid(x, y, k))
                        return k;
                }
            return goalHeading;
        };
        rq.motionValid = [&env](const data::Pose &p, int a) { return env.motionValid(p.x, p.y, p.h, a); };
        rq.stop = std::move(stop);
        rq.progress = std::move(progress);
        rq.stallSteps = stallSteps;
        rq.validActionsOnly = validActionsOnly;
        return runRollout(model, rq, counters);
    }
}  // namespace avin::planning::detail
