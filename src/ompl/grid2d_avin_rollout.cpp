#include "avin/ompl/grid2d_avin_rollout.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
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
        void writeXY(ob::State *s, double x, double y)
        {
            auto *r = s->as<ob::RealVectorStateSpace::StateType>();
            r->values[0] = x;
            r->values[1] = y;
        }
        void readXY(const ob::State *s, double &x, double &y)
        {
            const auto *r = s->as<ob::RealVectorStateSpace::StateType>();
            x = r->values[0];
            y = r->values[1];
        }
    }  // namespace

    Grid2DAVINRollout::Grid2DAVINRollout(const ob::SpaceInformationPtr &si, GridPtr grid)
      : Grid2DAStar(si, std::move(grid))
    {
        setName("Grid2DAVINRollout");
        specs_.optimizingPaths = false;  // a reactive policy: no cost guarantee
        // The A* parameters do not apply: the policy's diagonal moves never cut corners.
        params().remove("corner_cutting");
        params().remove("weight");
        declareParam<std::string>("model", this, &Grid2DAVINRollout::setModel, &Grid2DAVINRollout::getModel);
        declareParam<int>("max_steps", this, &Grid2DAVINRollout::setMaxSteps, &Grid2DAVINRollout::getMaxSteps,
                          "0:1:100000");
        declareParam<bool>("subgoals", this, &Grid2DAVINRollout::setSubgoals, &Grid2DAVINRollout::getSubgoals, "0,1");
        declareParam<int>("inference_threads", this, &Grid2DAVINRollout::setInferenceThreads,
                          &Grid2DAVINRollout::getInferenceThreads, "1:1:64");
        addPlannerProgressProperty("steps INTEGER", [this] { return std::to_string(getSteps()); });
        addPlannerProgressProperty("network calls INTEGER", [this] { return std::to_string(getNetworkCallsMade()); });
        addPlannerProgressProperty("inference time REAL", [this] { return ompl::toString(getInferenceTime()); });
    }

    Grid2DAVINRollout::~Grid2DAVINRollout() = default;

    void Grid2DAVINRollout::setModel(const std::string &path)
    {
        modelPath_ = path;
        setup_ = false;
    }

    void Grid2DAVINRollout::setMaxSteps(int steps)
    {
        detail::checkMaxSteps(getName(), steps);
        maxSteps_ = steps;
    }

    void Grid2DAVINRollout::setInferenceThreads(int threads)
    {
        detail::checkInferenceThreads(getName(), threads);
        inferenceThreads_ = threads;
    }

    void Grid2DAVINRollout::setup()
    {
        Grid2DAStar::setup();
        if (!setupError_.empty())
            return;  // Grid2DAStar reported the problem
        // Not thrown from here (Benchmark calls setup() outside its try block): solve() reports CRASH.
        try
        {
            if (!model_ || loadedModelPath_ != modelPath_)
            {
                model_.reset();
                model_ = detail::loadRolloutModel(getName(), modelPath_, false);
                loadedModelPath_ = modelPath_;
            }
        }
        catch (const std::exception &e)
        {
            setupError_ = e.what();
            OMPL_ERROR("%s: %s", getName().c_str(), setupError_.c_str());
            model_.reset();
            loadedModelPath_.clear();
        }
    }

    void Grid2DAVINRollout::clear()
    {
        Grid2DAStar::clear();
        steps_ = 0;
        networkCalls_ = 0;
        subgoalSteps_ = 0;
        inferenceTime_ = 0.0;
        rollout_.clear();
        outcome_ = detail::rolloutStopName(detail::RolloutStop::None);
    }

    void Grid2DAVINRollout::getPlannerData(ob::PlannerData &data) const
    {
        Grid2DAStar::getPlannerData(data);
        data.properties["steps INTEGER"] = std::to_string(getSteps());
        data.properties["network calls INTEGER"] = std::to_string(getNetworkCallsMade());
        data.properties["subgoal steps INTEGER"] = std::to_string(getSubgoalSteps());
        data.properties["inference time REAL"] = ompl::toString(getInferenceTime());
        data.properties["oscillation BOOLEAN"] =
            outcome_ == detail::rolloutStopName(detail::RolloutStop::Oscillation) ? "1" : "0";
        data.properties["collision BOOLEAN"] =
            outcome_ == detail::rolloutStopName(detail::RolloutStop::Collision) ? "1" : "0";
    }

    ob::PlannerStatus Grid2DAVINRollout::solve(const ob::PlannerTerminationCondition &ptc)
    {
        return detail::guardedSolve(getName(), [&] { return solveRollout(ptc); }, [this] { freeMemory(); });
    }

    ob::PlannerStatus Grid2DAVINRollout::solveRollout(const ob::PlannerTerminationCondition &ptc)
    {
        checkValidity();
        freeMemory();
        steps_ = 0;
        networkCalls_ = 0;
        subgoalSteps_ = 0;
        inferenceTime_ = 0.0;
        rollout_.clear();
        outcome_ = detail::rolloutStopName(detail::RolloutStop::None);
        if (!grid_ || !model_ || !setupError_.empty())
        {
            OMPL_ERROR("%s: not configured: %s", getName().c_str(),
                       setupError_.empty() ? "setup() did not run" : setupError_.c_str());
            return ob::PlannerStatus::CRASH;
        }
        if (!env_)
            env_ = std::make_unique<search::Grid2DEnvironment>(*grid_, false);  // the policy never cuts corners
        const ob::Goal *goal = pdef_->getGoal().get();
        const ob::State *target = nullptr;
        switch (detail::targetState(getName(), si_, goal, sampledGoal_, target))
        {
            case detail::GoalLookup::Unrecognized:
                return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
            case detail::GoalLookup::Invalid:
                return ob::PlannerStatus::INVALID_GOAL;
            case detail::GoalLookup::Found:
                break;
        }
        const ob::State *start = detail::firstValidStart(getName(), si_, pdef_);
        if (start == nullptr)
            return ob::PlannerStatus::INVALID_START;

        int sx = 0, sy = 0, gx = 0, gy = 0;
        bool startExact = false, goalExact = false, anyFree = false;
        if (!findAnchor(start, true, sx, sy, startExact, anyFree))
        {
            OMPL_ERROR("%s: no free cell next to the start is reachable by a valid motion", getName().c_str());
            return ob::PlannerStatus::INVALID_START;
        }
        const bool goalConnects = findAnchor(target, false, gx, gy, goalExact, anyFree);
        if (!goalConnects && !anyFree)
        {
            OMPL_ERROR("%s: no free cell next to the goal", getName().c_str());
            return ob::PlannerStatus::INVALID_GOAL;
        }
        if (ptc)
            return ob::PlannerStatus::TIMEOUT;

        const search::Grid2DEnvironment &env = *env_;
        learning::Model::setThreads(inferenceThreads_);
        std::vector<double> field;
        if (subgoals_)
            field = search::costToGoField2D(env, gx, gy);
        detail::RolloutQuery rq;
        rq.map = grid_.get();
        rq.start = {sx, sy, 0};
        rq.goal = {gx, gy, 0};
        rq.se2 = false;
        rq.numHeadings = 1;
        rq.maxSteps = maxSteps_ > 0 ? maxSteps_ : detail::defaultMaxSteps(env.width(), env.height());
        rq.costToGo = subgoals_ ? &field : nullptr;
        rq.motionValid = [&env](const data::Pose &p, int a) { return env.isFree(p.x, p.y) && env.moveValid(p.x, p.y, a); };
        rq.stop = [&ptc] { return ptc(); };
        detail::RolloutCounters counters{&steps_, &networkCalls_, &subgoalSteps_, &inferenceTime_};
        const auto t0 = std::chrono::steady_clock::now();
        const detail::RolloutTrace trace = detail::runRollout(*model_, rq, counters);
        searchTime_ = detail::secondsSince(t0);
        expansions_ = getNetworkCallsMade();
        rollout_ = trace.poses;
        outcome_ = detail::rolloutStopName(trace.stop);

        const bool reached = trace.stop == detail::RolloutStop::Goal;
        std::size_t n = trace.poses.size();
        if (!reached)
        {
            // The approximate solution ends at the first visit of the cell nearest to the goal state
            // (Euclidean), so it never contains a cycle.
            double tx, ty;
            readXY(target, tx, ty);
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
        const bool appendGoal = reached && goalConnects;
        auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
        path->append(start);
        ob::State *tmp = si_->allocState();
        for (std::size_t i = startExact ? 1 : 0; i < n; ++i)
        {
            if (appendGoal && goalExact && i + 1 == n)
                continue;  // the goal state itself is appended below
            double px, py;
            frame_.cellCenter(trace.poses[i].x, trace.poses[i].y, px, py);
            writeXY(tmp, px, py);
            path->append(tmp);
        }
        si_->freeState(tmp);
        if (appendGoal)
            path->append(target);

        double distance = 0.0;
        const bool satisfied = goal->isSatisfied(path->getState(path->getStateCount() - 1), &distance);
        const bool approximate = !(appendGoal && satisfied);
        for (std::size_t i = 0; i < path->getStateCount(); ++i)
            solution_.push_back(si_->cloneState(path->getState(i)));
        solutionExact_ = !approximate;
        pdef_->addSolutionPath(path, approximate, approximate ? distance : 0.0, getName());
        OMPL_INFORM("%s: %s solution with %zu states, length %.4f; rollout %s after %zu steps (%.3f ms, %.3f ms inference)",
                    getName().c_str(), approximate ? "approximate" : "exact", path->getStateCount(), path->length(),
                    outcome_.c_str(), getSteps(), 1e3 * getSearchTime(), 1e3 * getInferenceTime());
        return {true, approximate};
    }
}  // namespace avin::planning
