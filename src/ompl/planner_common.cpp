#include "planner_common.h"

#include <algorithm>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>

namespace avin::planning::detail
{
    const ompl::base::State *firstValidStart(const std::string &planner, const ompl::base::SpaceInformationPtr &si,
                                             const ompl::base::ProblemDefinitionPtr &pdef)
    {
        const unsigned int n = pdef->getStartStateCount();
        for (unsigned int i = 0; i < n; ++i)
        {
            const ompl::base::State *s = pdef->getStartState(i);
            if (si->satisfiesBounds(s) && si->isValid(s))
            {
                if (n > 1)
                    OMPL_DEBUG("%s: planning from start state %u (the first valid one of %u)", planner.c_str(), i, n);
                return s;
            }
            OMPL_WARN("%s: skipping start state %u: %s", planner.c_str(), i,
                      si->satisfiesBounds(s) ? "in collision" : "outside the bounds");
        }
        OMPL_ERROR("%s: no valid start state", planner.c_str());
        return nullptr;
    }

    GoalLookup targetState(const std::string &planner, const ompl::base::SpaceInformationPtr &si,
                           const ompl::base::Goal *goal, ompl::base::State *&sampled, const ompl::base::State *&target)
    {
        target = nullptr;
        if (goal->hasType(ompl::base::GOAL_STATE))
        {
            const ompl::base::State *g = goal->as<ompl::base::GoalState>()->getState();
            if (!si->satisfiesBounds(g) || !si->isValid(g))
            {
                OMPL_ERROR("%s: the goal state is %s", planner.c_str(),
                           si->satisfiesBounds(g) ? "in collision" : "outside the bounds");
                return GoalLookup::Invalid;
            }
            target = g;
            return GoalLookup::Found;
        }
        if (!goal->hasType(ompl::base::GOAL_SAMPLEABLE_REGION))
        {
            OMPL_ERROR("%s: unknown goal type: a GoalState or a GoalSampleableRegion is needed", planner.c_str());
            return GoalLookup::Unrecognized;
        }
        if (sampled == nullptr)
        {
            const auto *region = goal->as<ompl::base::GoalSampleableRegion>();
            if (region->canSample())
            {
                ompl::base::State *s = si->allocState();
                const unsigned int tries = std::min(1000u, region->maxSampleCount());
                for (unsigned int k = 0; k < tries; ++k)
                {
                    region->sampleGoal(s);
                    if (si->satisfiesBounds(s) && si->isValid(s))
                    {
                        sampled = s;
                        break;
                    }
                }
                if (sampled == nullptr)
                    si->freeState(s);
            }
        }
        if (sampled == nullptr)
        {
            OMPL_ERROR("%s: the goal region gave no valid goal state", planner.c_str());
            return GoalLookup::Invalid;
        }
        target = sampled;
        return GoalLookup::Found;
    }
}  // namespace avin::planning::detail
