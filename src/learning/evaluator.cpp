#include "avin/learning/evaluator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>

#include "avin/grid/error.h"
#include "avin/grid/map_io.h"
#include "avin/learning/model.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

namespace avin::learning
{
    void checkDatasetFitsNetwork(const data::Dataset &ds, const NetworkConfig &net, const std::string &source)
    {
        const bool se2 = ds.kind == data::DatasetKind::SE2;
        if (se2 != net.isSE2())
            throw InputError(source, "kind",
                             std::string("a ") + data::kindName(ds.kind) + " dataset does not fit the " + archName(net.arch) +
                                 " network (" + (se2 ? "SE(2) datasets need --arch AVINSE2" : "AVINSE2 needs an SE(2) dataset") + ")");
        if (!se2)
            return;
        if (ds.numHeadings != net.numOrientations)
            throw InputError(source, "headings", "the dataset has " + std::to_string(ds.numHeadings) +
                                                     " headings, the network " + std::to_string(net.numOrientations) +
                                                     " orientations");
        if (ds.footprint != net.footprint)
            throw InputError(source, "footprint", "the dataset's footprint is '" + ds.footprint + "', the network's '" +
                                                      net.footprint + "'");
        if (std::abs(ds.resolution - net.resolution) > 1e-9)
            throw InputError(source, "resolution", "the dataset's cells are " + std::to_string(ds.resolution) +
                                                       " m, the network's " + std::to_string(net.resolution) + " m");
    }

    const char *collisionName(EvalTaskRecord::Collision c)
    {
        switch (c)
        {
            case EvalTaskRecord::Collision::None:
                return "";
            case EvalTaskRecord::Collision::Pose:
                return "pose";
            case EvalTaskRecord::Collision::Motion:
                return "motion";
        }
        return "?";
    }

    std::shared_ptr<const search::SE2LatticeGeometry> datasetLatticeGeometry(const data::Dataset &ds,
                                                                             const std::string &source)
    {
        if (ds.footprint != "centauro")
            throw InputError(source, "footprint", "unknown footprint '" + ds.footprint + "'");
        return std::make_shared<const search::SE2LatticeGeometry>(grid::Footprint::centauro(), ds.resolution,
                                                                  ds.numHeadings);
    }

    data::RolloutOptions datasetRolloutOptions(const data::Dataset &ds, const std::vector<data::RolloutTask> &tasks,
                                               int windowSize, MapLattices &lattices, const std::string &source)
    {
        data::RolloutOptions ro;
        ro.windowSize = windowSize;
        ro.cornerCutting = ds.cornerCutting;
        if (ds.kind != data::DatasetKind::SE2)
            return ro;
        // The same motion checks as the expert's.
        const auto geometry = datasetLatticeGeometry(ds, source);
        for (const auto &t : tasks)
            if (!lattices.count(t.map))
                lattices[t.map] = std::make_unique<search::SE2LatticeEnvironment>(*t.map, geometry);
        ro.se2 = true;
        ro.numHeadings = ds.numHeadings;
        ro.turnCost = geometry->turnCost();
        ro.motionValid = [&lattices](const grid::OccupancyGrid &map, const data::Pose &p, int action) {
            return lattices.at(&map)->motionValid(p.x, p.y, p.h, action);
        };
        return ro;
    }

    data::RolloutTask rolloutTask(const data::Environment &env, const data::Task &t)
    {
        data::RolloutTask r;
        r.map = &env.map;
        r.start = t.path.empty() ? env.start : t.path.front();
        r.goal = t.goal;
        r.maxSteps = 2 * static_cast<int>(t.path.size() - 1);
        r.optimalCost = t.cost;
        return r;
    }

    std::vector<data::RolloutTask> rolloutTasks(const data::Dataset &ds, int maxEnvironments)
    {
        std::vector<data::RolloutTask> tasks;
        const std::size_t n = maxEnvironments > 0 ? std::min<std::size_t>(ds.environments.size(), maxEnvironments)
                                                  : ds.environments.size();
        for (std::size_t e = 0; e < n; ++e)
            for (const auto &t : ds.environments[e].tasks)
                tasks.push_back(rolloutTask(ds.environments[e], t));
        return tasks;
    }

    EvalMetrics evaluate(const Model &model, const data::Dataset &ds, const EvalOptions &opt)
    {
        if (opt.threads < 1 || opt.threads > 1024)
            throw InputError("--threads", "", "must be in 1..1024, got " + std::to_string(opt.threads));
        if (opt.timedTasks < 0)
            throw InputError("--timed", "", "must be >= 0 (0 = no timing), got " + std::to_string(opt.timedTasks));
        if (opt.maxEnvironments < 0)
            throw InputError("--max-envs", "", "must be >= 0 (0 = all), got " + std::to_string(opt.maxEnvironments));
        if (opt.maxBatch < 1)
            throw InputError("evaluate options", "maxBatch", "must be >= 1, got " + std::to_string(opt.maxBatch));
        checkDatasetFitsNetwork(ds, model.config(), "evaluate: dataset");
        const bool se2 = ds.kind == data::DatasetKind::SE2;
        Model::setThreads(opt.threads);
        EvalMetrics m;
        // The first nEnv environments, for the rollouts and the per-task records alike.
        const std::size_t nEnv = opt.maxEnvironments > 0 ? std::min<std::size_t>(ds.environments.size(), opt.maxEnvironments)
                                                         : ds.environments.size();
        const auto tasks = rolloutTasks(ds, static_cast<int>(nEnv));
        m.tasks = tasks.size();
        if (tasks.empty())
            return m;
        MapLattices lattices;
        auto ro = datasetRolloutOptions(ds, tasks, model.config().mapSize, lattices, "evaluate: dataset");
        ro.maxBatch = opt.maxBatch;
        ro.validActionsOnly = opt.validActionsOnly;

        // Accuracy: the network's first action from the start against the expert's, full paths.
        std::size_t correct = 0;
        {
            for (std::size_t e = 0; e < nEnv; ++e)
                for (std::size_t k = 0; k < ds.environments[e].tasks.size(); ++k)
                {
                    const auto &t = ds.environments[e].tasks[k];
                    EvalTaskRecord r;
                    r.environment = e;
                    r.task = k;
                    r.start = t.path.front();
                    r.goal = t.goal;
                    r.expertActions = static_cast<int>(t.path.size()) - 1;
                    r.optimalCost = t.cost;
                    r.expertFirstAction = data::pathActions({t.path[0], t.path[1]}, ds.kind, ds.numHeadings)[0];
                    m.perTask.push_back(r);
                }
            data::WindowBatch w;
            std::vector<int> actions;
            for (std::size_t begin = 0; begin < tasks.size(); begin += static_cast<std::size_t>(opt.maxBatch))
            {
                const std::size_t end = std::min(tasks.size(), begin + static_cast<std::size_t>(opt.maxBatch));
                w.resize(ro.windowSize, static_cast<int>(end - begin));
                for (std::size_t i = begin; i < end; ++i)
                {
                    data::fillWindow(*tasks[i].map, tasks[i].start, tasks[i].goal, se2, w, static_cast<int>(i - begin));
                    if (opt.validActionsOnly)
                        data::allowValidActions(*tasks[i].map, tasks[i].start, ro, w, static_cast<int>(i - begin));
                }
                model.act(w, actions);
                for (std::size_t i = begin; i < end; ++i)
                {
                    correct += actions[i - begin] == m.perTask[i].expertFirstAction;
                    m.perTask[i].networkFirstAction = actions[i - begin];
                }
            }
        }
        m.accuracy = static_cast<double>(correct) / tasks.size();

        const auto results = data::rollout(tasks, model.policy(), ro);
        std::size_t ok = 0;
        double relSum = 0, lenSum = 0, optSum = 0;
        for (std::size_t i = 0; i < results.size(); ++i)
        {
            ++m.outcomes[static_cast<int>(results[i].outcome)];
            m.perTask[i].outcome = results[i].outcome;
            m.perTask[i].steps = results[i].steps;
            m.perTask[i].cost = results[i].cost;
            if (results[i].outcome == data::RolloutOutcome::Collision)
            {
                const data::Pose from = results[i].path.back();
                const data::Pose to = data::applyAction(from, results[i].refusedAction, se2, ro.numHeadings);
                const auto &map = *tasks[i].map;
                const bool blocked = se2 ? !lattices.at(&map)->poseValid(to.x, to.y, to.h)
                                         : map.occupied(to.x, to.y);  // off the map counts as occupied
                m.perTask[i].collision = blocked ? EvalTaskRecord::Collision::Pose : EvalTaskRecord::Collision::Motion;
                ++(blocked ? m.poseCollisions : m.motionCollisions);
            }
            if (!results[i].success())
                continue;
            ++ok;
            relSum += results[i].cost / tasks[i].optimalCost - 1.0;
            lenSum += results[i].cost;
            optSum += tasks[i].optimalCost;
        }
        m.success = static_cast<double>(ok) / tasks.size();
        m.pathDifference = ok ? relSum / ok : 0.0;
        m.pathDifferenceSum = ok ? lenSum / optSum - 1.0 : 0.0;

        // Planning time: full-path rollouts one at a time at batch 1 (what a planner call costs),
        // including building the shifted input window after every step.
        if (opt.timedTasks > 0)
        {
            ro.maxBatch = 1;
            std::vector<double> ms;
            const std::size_t n = std::min<std::size_t>(tasks.size(), static_cast<std::size_t>(opt.timedTasks));
            for (std::size_t i = 0; i < n; ++i)
            {
                const auto t0 = std::chrono::steady_clock::now();
                data::rollout({tasks[i]}, model.policy(), ro);
                ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            }
            double s = 0;
            for (double x : ms)
                s += x;
            m.timedTasks = n;
            m.meanPlanningMs = s / n;
            std::nth_element(ms.begin(), ms.begin() + static_cast<long>(n / 2), ms.end());
            m.medianPlanningMs = ms[n / 2];
        }
        m.peakRssMiB = peakRssMiB();
        return m;
    }

    data::Dataset datasetFromMovingAI(const std::string &mapPath, const std::string &scenPath, int maxTasks,
                                      bool cornerCutting, MovingAIReport *report)
    {
        if (maxTasks < 0)
            throw InputError("--max-tasks", "", "must be >= 0 (0 = all), got " + std::to_string(maxTasks));
        const auto map = grid::loadMovingAIMap(mapPath);
        const auto entries = grid::loadMovingAIScen(scenPath);
        data::Dataset ds;
        ds.kind = data::DatasetKind::Grid2D;
        ds.size = std::max(map.width(), map.height());
        ds.cornerCutting = cornerCutting;
        const search::Grid2DEnvironment env(map, cornerCutting);
        search::AStar<search::Grid2DEnvironment> dijkstra(env);
        MovingAIReport rep;
        for (std::size_t i = 0; i < entries.size() && (maxTasks <= 0 || rep.tasks < std::size_t(maxTasks)); ++i)
        {
            const auto &e = entries[i];
            const std::string line = "line " + std::to_string(i + 2);
            if (e.mapWidth != map.width() || e.mapHeight != map.height())
                throw InputError(scenPath, line,
                                 "map size " + std::to_string(e.mapWidth) + "x" + std::to_string(e.mapHeight) +
                                     " differs from " + mapPath + "'s " + std::to_string(map.width()) + "x" +
                                     std::to_string(map.height()));
            int sx, sy, gx, gy;
            e.startCell(sx, sy);
            e.goalCell(gx, gy);
            if (!env.isFree(sx, sy) || !env.isFree(gx, gy))
                throw InputError(scenPath, line, "start or goal is blocked or outside the map");
            if (sx == gx && sy == gy)
            {
                ++rep.trivial;
                continue;
            }
            // The generator's expert: the Dijkstra tree from the start (its tie-breaking), not A*'s.
            const int goal = env.stateId(gx, gy);
            dijkstra.solve(env.stateId(sx, sy), [goal](int s) { return s == goal; }, search::ZeroHeuristic{});
            if (!dijkstra.isClosed(goal))
            {
                ++rep.unreachable;
                continue;
            }
            data::Environment en;
            en.map = map;
            en.start = data::Pose{sx, sy, 0};
            data::Task t;
            t.goal = data::Pose{gx, gy, 0};
            t.cost = dijkstra.cost(goal);
            if (e.optimalLength > 0 && std::abs(t.cost - e.optimalLength) <= 1e-4 * e.optimalLength)
                t.cost = e.optimalLength;
            else if (e.optimalLength > 0)
                ++rep.lengthMismatch;
            for (int s : dijkstra.pathTo(goal))
                t.path.push_back(data::Pose{env.cellX(s), env.cellY(s), 0});
            en.tasks.push_back(std::move(t));
            ds.environments.push_back(std::move(en));
            ++rep.tasks;
        }
        if (report)
            *report = rep;
        return ds;
    }
}  // namespace avin::learning
