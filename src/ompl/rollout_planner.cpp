#include "avin/ompl/rollout_planner.h"

#include <ompl/util/String.h>

#include "avin/learning/model.h"
#include "avin/ompl/grid2d_astar.h"
#include "avin/ompl/lattice_astar.h"
#include "rollout_core.h"

namespace avin::planning
{
    template <class SearchPlanner>
    RolloutPlanner<SearchPlanner>::~RolloutPlanner() = default;

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::setModel(const std::string &path)
    {
        modelPath_ = path;
        this->setup_ = false;
    }

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::setMaxSteps(int steps)
    {
        detail::checkMaxSteps(this->getName(), steps);
        maxSteps_ = steps;
    }

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::setInferenceThreads(int threads)
    {
        detail::checkInferenceThreads(this->getName(), threads);
        inferenceThreads_ = threads;
    }

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::clear()
    {
        SearchPlanner::clear();
        resetRollout();
    }

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::getPlannerData(ompl::base::PlannerData &data) const
    {
        SearchPlanner::getPlannerData(data);
        data.properties["steps INTEGER"] = std::to_string(getSteps());
        data.properties["network calls INTEGER"] = std::to_string(getNetworkCallsMade());
        data.properties["subgoal steps INTEGER"] = std::to_string(getSubgoalSteps());
        data.properties["inference time REAL"] = ompl::toString(getInferenceTime());
        data.properties["oscillation BOOLEAN"] =
            outcome_ == detail::rolloutStopName(detail::RolloutStop::Oscillation) ? "1" : "0";
        data.properties["collision BOOLEAN"] =
            outcome_ == detail::rolloutStopName(detail::RolloutStop::Collision) ? "1" : "0";
    }

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::loadModel()
    {
        if (model_ && loadedModelPath_ == modelPath_)
            return;
        model_.reset();
        model_ = detail::loadRolloutModel(this->getName(), modelPath_, se2_);
        loadedModelPath_ = modelPath_;
    }

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::unloadModel()
    {
        model_.reset();
        loadedModelPath_.clear();
    }

    template <class SearchPlanner>
    void RolloutPlanner<SearchPlanner>::resetRollout()
    {
        steps_ = 0;
        networkCalls_ = 0;
        subgoalSteps_ = 0;
        inferenceTime_ = 0.0;
        rollout_.clear();
        outcome_ = detail::rolloutStopName(detail::RolloutStop::None);
    }

    template class RolloutPlanner<LatticeAStar>;
    template class RolloutPlanner<Grid2DAStar>;
}  // namespace avin::planning
