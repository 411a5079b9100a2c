#include "avin/ompl/discrete_search_planner.h"

#include <cmath>
#include <stdexcept>

#include <ompl/base/SpaceInformation.h>
#include <ompl/util/String.h>

#include "planner_common.h"

namespace avin::planning
{
    namespace ob = ompl::base;

    DiscreteSearchPlanner::DiscreteSearchPlanner(const ob::SpaceInformationPtr &si, const std::string &name)
      : ob::Planner(si, name)
    {
        declareParam<double>("weight", this, &DiscreteSearchPlanner::setWeight, &DiscreteSearchPlanner::getWeight,
                             "1.:0.1:10.");
        addPlannerProgressProperty("expansions INTEGER", [this] { return std::to_string(getExpansions()); });
        addPlannerProgressProperty("search time REAL", [this] { return ompl::toString(getSearchTime()); });
    }

    DiscreteSearchPlanner::~DiscreteSearchPlanner()
    {
        // Not freeMemory(): a derived class's override must not run from the base destructor.
        for (auto *s : solution_)
            si_->freeState(s);
        freeSampledGoal();
    }

    void DiscreteSearchPlanner::setWeight(double weight)
    {
        if (!std::isfinite(weight) || weight < 1.0)
            throw std::invalid_argument(getName() + ": weight must be finite and >= 1, got " + ompl::toString(weight));
        weight_ = weight;
    }

    void DiscreteSearchPlanner::freeSampledGoal()
    {
        if (sampledGoal_ != nullptr)
        {
            si_->freeState(sampledGoal_);
            sampledGoal_ = nullptr;
        }
    }

    void DiscreteSearchPlanner::freeMemory()
    {
        for (auto *s : solution_)
            si_->freeState(s);
        solution_.clear();
        solutionExact_ = false;
    }

    void DiscreteSearchPlanner::clear()
    {
        Planner::clear();
        freeMemory();
        freeSampledGoal();
        expansions_ = 0;
        searchTime_ = 0.0;
    }

    void DiscreteSearchPlanner::setProblemDefinition(const ob::ProblemDefinitionPtr &pdef)
    {
        Planner::setProblemDefinition(pdef);
        freeSampledGoal();
    }

    ob::PlannerStatus DiscreteSearchPlanner::solve(const ob::PlannerTerminationCondition &ptc)
    {
        return detail::guardedSolve(getName(), [&] { return solveImpl(ptc); }, [this] { freeMemory(); });
    }

    bool DiscreteSearchPlanner::findStartAndTarget(const ob::State *&start, const ob::State *&target,
                                                   ob::PlannerStatus &status)
    {
        switch (detail::targetState(getName(), si_, pdef_->getGoal().get(), sampledGoal_, target))
        {
            case detail::GoalLookup::Unrecognized:
                status = ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
                return false;
            case detail::GoalLookup::Invalid:
                status = ob::PlannerStatus::INVALID_GOAL;
                return false;
            case detail::GoalLookup::Found:
                break;
        }
        start = detail::firstValidStart(getName(), si_, pdef_);
        if (start == nullptr)
        {
            status = ob::PlannerStatus::INVALID_START;
            return false;
        }
        return true;
    }

    std::shared_ptr<ompl::geometric::PathGeometric> DiscreteSearchPlanner::anchoredPath(
        const ob::State *start, std::size_t count, bool startExact, bool goalExact, const ob::State *target,
        bool goalAppended, const std::function<void(std::size_t, ob::State *)> &toState) const
    {
        auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
        path->append(start);
        ob::State *tmp = si_->allocState();
        for (std::size_t i = startExact ? 1 : 0; i < count; ++i)
        {
            if (goalAppended && goalExact && i + 1 == count)
                continue;  // the target itself is appended below
            toState(i, tmp);
            path->append(tmp);
        }
        si_->freeState(tmp);
        if (goalAppended)
            path->append(target);
        return path;
    }

    bool DiscreteSearchPlanner::addSolution(const std::shared_ptr<ompl::geometric::PathGeometric> &path,
                                            bool goalAppended)
    {
        double distance = 0.0;
        const bool satisfied = pdef_->getGoal()->isSatisfied(path->getState(path->getStateCount() - 1), &distance);
        const bool approximate = !(goalAppended && satisfied);
        for (std::size_t i = 0; i < path->getStateCount(); ++i)
            solution_.push_back(si_->cloneState(path->getState(i)));
        solutionExact_ = !approximate;
        pdef_->addSolutionPath(path, approximate, approximate ? distance : 0.0, getName());
        return approximate;
    }

    void DiscreteSearchPlanner::getPlannerData(ob::PlannerData &data) const
    {
        Planner::getPlannerData(data);
        if (solution_.empty())
            return;
        data.addStartVertex(ob::PlannerDataVertex(solution_.front()));
        for (std::size_t i = 1; i < solution_.size(); ++i)
            data.addEdge(ob::PlannerDataVertex(solution_[i - 1]), ob::PlannerDataVertex(solution_[i]),
                         ob::PlannerDataEdge(), ob::Cost(si_->distance(solution_[i - 1], solution_[i])));
        if (solutionExact_)
            data.markGoalState(solution_.back());
    }
}  // namespace avin::planning
