#include "avin/ompl/grid2d_avin_rollout.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <ompl/base/SpaceInformation.h>
#include <ompl/util/Console.h>
#include <ompl/util/String.h>

#include "avin/learning/model.h"
#include "planner_common.h"
#include "rollout_core.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    namespace
    {
        void readXY(const ob::State *s, double &x, double &y)
        {
            const auto *r = s->as<ob::RealVectorStateSpace::StateType>();
            x = r->values[0];
            y = r->values[1];
        }
    }  // namespace

    Grid2DAVINRollout::Grid2DAVINRollout(const ob::SpaceInformationPtr &si, GridPtr grid)
      : RolloutPlanner<Grid2DAStar>(si, std::move(grid), "Grid2DAVINRollout", false)
    {
        // The policy's diagonal moves follow the problem's motion validator (setup()), not a parameter.
        params().remove("corner_cutting");
    }

    Grid2DAVINRollout::~Grid2DAVINRollout() = default;

    void Grid2DAVINRollout::setup()
    {
        Grid2DAStar::setup();
        if (!setupError_.empty())
            return;  // Grid2DAStar reported the problem
        // Not thrown from here (Benchmark calls setup() outside its try block): solve() reports CRASH.
        try
        {
            loadModel();
            // Move by the problem's rule, so that every path the rollout returns is valid there.
            const auto mv = std::dynamic_pointer_cast<GridMotionValidator>(si_->getMotionValidator());
            const bool worldCuts = mv && mv->getAllowCornerCutting();
            setCornerCutting(worldCuts);
            const std::optional<bool> trainedCuts = learning::cardCornerCutting(getModel());
            if (trainedCuts.value_or(false) != worldCuts)
                OMPL_WARN("%s: model %s was trained %s corner cutting%s, the problem has it %s: the policy plans "
                          "for another move rule",
                          getName().c_str(), getModel().c_str(), trainedCuts.value_or(false) ? "with" : "without",
                          trainedCuts ? "" : " (its card does not say; assumed)", worldCuts ? "on" : "off");
        }
        catch (const std::exception &e)
        {
            setupError_ = e.what();
            OMPL_ERROR("%s: %s", getName().c_str(), setupError_.c_str());
            unloadModel();
        }
    }

    void Grid2DAVINRollout::beginQuery()
    {
        resetRollout();
    }

    Grid2DAStar::GridOutcome Grid2DAVINRollout::searchGrid(const GridQuery &q)
    {
        if (!model_)
            throw std::runtime_error("no model loaded (parameter model; setup() did not run?)");
        const search::Grid2DEnvironment &env = *env_;
        learning::Model::setThreads(inferenceThreads_);
        std::vector<double> field;
        if (subgoals_)
        {
            // Over the whole map (16 M cells on a 4000 x 4000 grid): it must end with the time limit.
            field = search::costToGoField2D(env, q.goalX, q.goalY, q.options.stop);
            if (field.empty())
            {
                outcome_ = detail::rolloutStopName(detail::RolloutStop::Terminated);
                GridOutcome stopped;
                stopped.result.stopped = true;
                return stopped;
            }
        }
        detail::RolloutQuery rq;
        rq.map = grid_.get();
        rq.start = {env.cellX(q.startId), env.cellY(q.startId), 0};
        rq.goal = {q.goalX, q.goalY, 0};
        rq.se2 = false;
        rq.numHeadings = 1;
        rq.maxSteps = maxSteps_ > 0 ? maxSteps_ : detail::defaultMaxSteps(env.width(), env.height());
        rq.costToGo = subgoals_ ? &field : nullptr;
        rq.motionValid = [&env](const data::Pose &p, int a) { return env.isFree(p.x, p.y) && env.moveValid(p.x, p.y, a); };
        rq.stop = q.options.stop;
        rq.validActionsOnly = validActionsOnly_;
        detail::RolloutCounters counters{&steps_, &networkCalls_, &subgoalSteps_, &inferenceTime_};
        const detail::RolloutTrace trace = detail::runRollout(*model_, rq, counters);
        rollout_ = trace.poses;
        outcome_ = detail::rolloutStopName(trace.stop);
        OMPL_DEBUG("%s: rollout %s after %zu steps (%.3f ms inference)", getName().c_str(), outcome_.c_str(), getSteps(),
                   1e3 * getInferenceTime());

        GridOutcome out;
        out.result.found = trace.stop == detail::RolloutStop::Goal;
        out.result.stopped = trace.stop == detail::RolloutStop::Terminated;
        out.result.stats.expansions = getNetworkCallsMade();
        std::size_t n = trace.poses.size();
        if (!out.result.found)
        {
            // The approximate solution ends at the first visit of the cell nearest to the goal state
            // (Euclidean), so it never contains a cycle.
            double tx, ty;
            readXY(q.target, tx, ty);
            double best = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < trace.poses.size(); ++i)
            {
                double px, py;
                frame_.cellCenter(trace.poses[i].x, trace.poses[i].y, px, py);
                const double d = std::hypot(px - tx, py - ty);
                if (d < best)
                {
                    best = d;
                    n = i + 1;
                }
            }
        }
        for (std::size_t i = 0; i < n; ++i)
            out.ids.push_back(env.stateId(trace.poses[i].x, trace.poses[i].y));
        return out;
    }
}  // namespace avin::planning
