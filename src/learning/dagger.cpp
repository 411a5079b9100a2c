#include "avin/learning/dagger.h"

#include <algorithm>
#include <string>
#include <vector>

#include "avin/grid/error.h"
#include "avin/grid/random.h"
#include "avin/learning/evaluator.h"
#include "avin/learning/model.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

namespace avin::learning
{
    namespace
    {
        constexpr std::size_t ENVIRONMENTS_PER_CHUNK = 64;  // rolled out together; bounds the lattices held

        /** The expert's optimal path from @p from to @p goal in @p env (Dijkstra: A* without a heuristic,
         *  as the dataset's generator plans), or an empty task when the goal is unreachable. */
        template <class Env, class Encode, class Decode>
        data::Task expertTask(const Env &env, const data::Pose &from, const data::Pose &goal, Encode encode, Decode decode)
        {
            search::AStar<Env> dijkstra(env);
            const auto r = dijkstra.solve(encode(from), encode(goal), search::ZeroHeuristic{});
            data::Task t;
            if (!r.found)
                return t;
            t.goal = goal;
            t.cost = r.cost;
            for (int s : r.path)
                t.path.push_back(decode(s));
            return t;
        }

        /** The poses of one rollout that become new tasks: where a failed rollout ended, then poses
         *  off the expert's path (never the start or the goal), drawn without replacement. */
        std::vector<data::Pose> chosenPoses(const data::RolloutResult &r, const data::Task &expert, int count, grid::Rng &rng)
        {
            std::vector<data::Pose> chosen;
            if (!r.success())
                chosen.push_back(r.path.back());
            std::vector<data::Pose> offPath;
            for (std::size_t i = 1; i < r.path.size(); ++i)
            {
                const auto &p = r.path[i];
                if (p == expert.goal || (!r.success() && p == r.path.back()))
                    continue;
                if (std::find(expert.path.begin(), expert.path.end(), p) != expert.path.end())
                    continue;
                if (std::find(offPath.begin(), offPath.end(), p) == offPath.end())
                    offPath.push_back(p);
            }
            while (static_cast<int>(chosen.size()) < count && !offPath.empty())
            {
                const auto k = static_cast<std::size_t>(rng.uniformInt(0, static_cast<std::int64_t>(offPath.size())));
                chosen.push_back(offPath[k]);
                offPath.erase(offPath.begin() + static_cast<std::ptrdiff_t>(k));
            }
            return chosen;  // at most count: the caller asks for count >= 1
        }
    }  // namespace

    data::Dataset aggregateExpertStates(const Model &model, const data::Dataset &ds, const DaggerOptions &o,
                                        DaggerSummary *summaryOut)
    {
        if (o.statesPerTask < 1)
            throw InputError("--states-per-task", "", "must be >= 1, got " + std::to_string(o.statesPerTask));
        if (o.maxEnvironments < 0)
            throw InputError("--max-envs", "", "must be >= 0 (0 = all), got " + std::to_string(o.maxEnvironments));
        if (o.threads < 1 || o.threads > 1024)
            throw InputError("--threads", "", "must be in 1..1024, got " + std::to_string(o.threads));
        if (o.maxBatch < 1)
            throw InputError("dagger options", "maxBatch", "must be >= 1, got " + std::to_string(o.maxBatch));
        checkDatasetFitsNetwork(ds, model.config(), "dagger: dataset");
        Model::setThreads(o.threads);
        const bool se2 = ds.kind == data::DatasetKind::SE2;

        data::Dataset out = ds;  // the header, and the input's environments unless only new ones are wanted
        if (!o.keepOriginal)
            out.environments.clear();

        DaggerSummary sum;
        const std::size_t nEnv = o.maxEnvironments > 0 ? std::min<std::size_t>(ds.environments.size(), o.maxEnvironments)
                                                       : ds.environments.size();
        std::size_t totalTasks = 0;
        for (std::size_t e = 0; e < nEnv; ++e)
            totalTasks += ds.environments[e].tasks.size();
        std::size_t taskIndex = 0;  // over the whole dataset: the draw does not depend on the chunking
        for (std::size_t begin = 0; begin < nEnv; begin += ENVIRONMENTS_PER_CHUNK)
        {
            const std::size_t end = std::min(nEnv, begin + ENVIRONMENTS_PER_CHUNK);
            std::vector<data::RolloutTask> tasks;
            std::vector<std::pair<std::size_t, std::size_t>> refs;  // (environment, task)
            for (std::size_t e = begin; e < end; ++e)
                for (std::size_t k = 0; k < ds.environments[e].tasks.size(); ++k)
                {
                    tasks.push_back(rolloutTask(ds.environments[e], ds.environments[e].tasks[k]));
                    refs.emplace_back(e, k);
                }
            MapLattices lattices;
            auto ro = datasetRolloutOptions(ds, tasks, model.config().mapSize, lattices, "dagger: dataset");
            ro.maxBatch = o.maxBatch;
            const auto results = data::rollout(tasks, model.policy(), ro);
            for (std::size_t i = 0; i < results.size(); ++i, ++taskIndex)
            {
                const auto &r = results[i];
                const auto &env = ds.environments[refs[i].first];
                const auto &expert = env.tasks[refs[i].second];
                ++sum.rollouts;
                const bool suboptimal = r.success() && r.cost > expert.cost + 1e-6;
                if (!r.success())
                    ++sum.failed;
                else if (suboptimal)
                    ++sum.suboptimal;
                else
                    continue;
                grid::Rng rng(grid::Rng::deriveSeed(o.seed, taskIndex));
                for (const auto &p : chosenPoses(r, expert, o.statesPerTask, rng))
                {
                    data::Task t;
                    if (se2)
                    {
                        const auto &lat = *lattices.at(&env.map);
                        t = expertTask(
                            lat, p, expert.goal, [&](const data::Pose &q) { return lat.stateId(q.x, q.y, q.h); },
                            [&](int s) { return data::Pose{lat.cellX(s), lat.cellY(s), lat.heading(s)}; });
                    }
                    else
                    {
                        const search::Grid2DEnvironment g(env.map, ds.cornerCutting);
                        t = expertTask(
                            g, p, expert.goal, [&](const data::Pose &q) { return g.stateId(q.x, q.y); },
                            [&](int s) { return data::Pose{g.cellX(s), g.cellY(s), 0}; });
                    }
                    if (t.path.size() < 2)
                    {
                        ++sum.unreachable;
                        continue;
                    }
                    data::Environment added;
                    added.map = env.map;
                    added.start = p;
                    added.tasks.push_back(std::move(t));
                    out.environments.push_back(std::move(added));
                    ++sum.statesAdded;
                }
            }
            if (o.progress)
                o.progress(taskIndex, totalTasks);
        }
        if (summaryOut)
            *summaryOut = sum;
        return out;
    }
}  // namespace avin::learning
