#include "avin/ompl/avin_rollout.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <ompl/util/Console.h>
#include <ompl/util/String.h>

#include "avin/learning/model.h"
#include "planner_common.h"
#include "rollout_core.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    AVINRollout::AVINRollout(const ob::SpaceInformationPtr &si, FootprintWorldPtr world)
      : RolloutPlanner<LatticeAStar>(si, std::move(world), "AVINRollout", true)
    {
        params().remove("heuristic");  // the lattice search's heuristic does not apply to a rollout
    }

    AVINRollout::~AVINRollout() = default;

    void AVINRollout::setup()
    {
        LatticeAStar::setup();
        if (!astar_)
            return;  // LatticeAStar reported the problem
        // Not thrown from here (Benchmark calls setup() outside its try block): solve() reports CRASH.
        try
        {
            loadModel();
            detail::checkLatticeModel(getName(), modelPath_, *model_, *world_->lattice, world_->frame.resolution());
        }
        catch (const std::exception &e)
        {
            setupError_ = e.what();
            OMPL_ERROR("%s: %s", getName().c_str(), setupError_.c_str());
            unloadModel();
            astar_.reset();
        }
    }

    LatticeAStar::LatticeOutcome AVINRollout::searchLattice(const LatticeQuery &q)
    {
        const auto &env = *world_->lattice;
        resetRollout();
        learning::Model::setThreads(inferenceThreads_);

        detail::RolloutCounters counters{&steps_, &networkCalls_, &subgoalSteps_, &inferenceTime_};
        const int maxSteps = maxSteps_ > 0 ? maxSteps_ : detail::defaultMaxSteps(env.width(), env.height());
        const auto t1 = std::chrono::steady_clock::now();
        double fieldSeconds = 0.0;
        const detail::RolloutTrace trace =
            detail::runLatticeRollout(*model_, env, world_->grid, q.startId, q.goal.ix, q.goal.iy, q.goal.heading,
                                      maxSteps, subgoals_, q.options.stop, counters, fieldSeconds, {}, 0,
                                      validActionsOnly_);
        heuristicTime_ = fieldSeconds;
        searchTime_ = detail::secondsSince(t1) - fieldSeconds;
        rollout_ = trace.poses;
        outcome_ = detail::rolloutStopName(trace.stop);

        LatticeOutcome out;
        out.result.found = trace.stop == detail::RolloutStop::Goal;
        out.result.stopped = trace.stop == detail::RolloutStop::Terminated;
        out.result.stats.expansions = getNetworkCallsMade();
        std::vector<int> ids;
        ids.reserve(trace.poses.size());
        for (const auto &p : trace.poses)
            ids.push_back(env.stateId(p.x, p.y, p.h));
        std::size_t n = ids.size();
        if (!out.result.found)
        {
            // The approximate solution ends at the first visit of the pose nearest to the goal
            // (LatticeAStar's isGoal tracks it in *q.nearest); it never contains a cycle.
            for (const int s : ids)
                q.isGoal(s);
            n = 1;
            for (std::size_t i = 0; i < ids.size(); ++i)
                if (ids[i] == *q.nearest)
                {
                    n = i + 1;
                    break;
                }
        }
        out.ids.assign(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(n));
        out.cost = 0.0;
        for (std::size_t i = 0; i + 1 < n; ++i)
            out.cost += env.geometry().motions()[static_cast<std::size_t>(trace.actions[i])].cost;
        OMPL_DEBUG("%s: rollout %s after %zu steps (%zu network calls, %zu with a subgoal, %.3f ms inference)",
                   getName().c_str(), outcome_.c_str(), getSteps(), getNetworkCallsMade(), getSubgoalSteps(),
                   1e3 * getInferenceTime());
        return out;
    }
}  // namespace avin::planning
