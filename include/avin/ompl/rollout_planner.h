#pragma once
// RolloutPlanner: what the two network-rollout planners (AVINRollout on the SE(2) lattice,
// Grid2DAVINRollout on the 2D grid) share on top of the search planner they derive from: the
// model file and the rollout parameters (declared as OMPL parameters), the live counters published
// as progress properties and planner data, the visited poses and the rollout outcome.
// Torch-free header (the network sits behind avin::learning::Model).
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/PlannerData.h>
#include <ompl/util/String.h>

#include "avin/data/dataset.h"

namespace avin::learning
{
    class Model;
}  // namespace avin::learning

namespace avin::planning
{
    /** \brief Parameters, counters and planner data of a network-rollout planner built on
        @p SearchPlanner (LatticeAStar or Grid2DAStar; explicitly instantiated for both). */
    template <class SearchPlanner>
    class RolloutPlanner : public SearchPlanner
    {
    public:
        /** \brief The model file; loaded at the next setup(). */
        void setModel(const std::string &path);
        /** \brief The model file. */
        std::string getModel() const
        {
            return modelPath_;
        }
        /** \brief Actions before the rollout gives up; 0 = 4 x (map width + height).
            @throws std::invalid_argument if negative. */
        void setMaxSteps(int steps);
        /** \brief The step limit (0 = automatic). */
        int getMaxSteps() const
        {
            return maxSteps_;
        }
        /** \brief Show a subgoal (least 2D cost-to-go in the window) when the goal is outside the window. */
        void setSubgoals(bool subgoals)
        {
            subgoals_ = subgoals;
        }
        /** \brief Whether subgoals are used. */
        bool getSubgoals() const
        {
            return subgoals_;
        }
        /** \brief Valid-action masking (beyond the paper): the network chooses among the actions
            whose motion is valid, so the rollout ends in a collision only when none is. Off (the
            default): the paper's pure rollout, which stops at the first invalid choice. */
        void setValidActionsOnly(bool on)
        {
            validActionsOnly_ = on;
        }
        /** \brief Whether valid-action masking is on. */
        bool getValidActionsOnly() const
        {
            return validActionsOnly_;
        }
        /** \brief LibTorch intra-op threads for inference (process-wide), 1..256.
            @throws std::invalid_argument otherwise. */
        void setInferenceThreads(int threads);
        /** \brief The inference thread count. */
        int getInferenceThreads() const
        {
            return inferenceThreads_;
        }

        /** \brief Actions chosen by the last solve() (live while it runs). */
        std::size_t getSteps() const
        {
            return steps_.load(std::memory_order_relaxed);
        }
        /** \brief Network calls of the last solve() (live). */
        std::size_t getNetworkCallsMade() const
        {
            return networkCalls_.load(std::memory_order_relaxed);
        }
        /** \brief Network calls of the last solve() that were shown a subgoal instead of the goal. */
        std::size_t getSubgoalSteps() const
        {
            return subgoalSteps_.load(std::memory_order_relaxed);
        }
        /** \brief Seconds inside the network in the last solve() (live). */
        double getInferenceTime() const
        {
            return inferenceTime_.load(std::memory_order_relaxed);
        }
        /** \brief The poses the last rollout visited (cells; heading index, 0 in 2D), start anchor
            first; after an oscillation the repeated pose is the last. The solution is a prefix. */
        const std::vector<data::Pose> &getRollout() const
        {
            return rollout_;
        }
        /** \brief Why the last rollout ended: none | goal | collision | step_limit | oscillation |
            stalled | terminated. */
        std::string getRolloutOutcome() const
        {
            return outcome_;
        }

        /** \brief The search planner's clear(), then the per-query rollout state. */
        void clear() override;
        /** \brief The search planner's data plus the rollout's counters and outcome flags. */
        void getPlannerData(ompl::base::PlannerData &data) const override;

    protected:
        /** \brief Declares the parameters and progress properties; @p se2 selects which models
            loadModel() accepts (AVIN-SE2, or the 2D networks). */
        template <class World>
        RolloutPlanner(const ompl::base::SpaceInformationPtr &si, World world, const std::string &name, bool se2);
        ~RolloutPlanner() override;

        /** \brief Loads the model when the file changed. @throws std::runtime_error naming the
            planner, the file and what is wrong (wrong kind of network, unreadable file). */
        void loadModel();
        /** \brief Forgets the loaded model (after a failed setup). */
        void unloadModel();
        /** \brief Zeroes the counters, the rollout and its outcome (clear() and every query). */
        void resetRollout();

        std::string modelPath_;
        std::string loadedModelPath_;
        std::shared_ptr<const learning::Model> model_;
        bool se2_{false};
        int maxSteps_{0};
        bool subgoals_{true};
        bool validActionsOnly_{false};
        int inferenceThreads_{1};

        std::atomic<std::size_t> steps_{0};
        std::atomic<std::size_t> networkCalls_{0};
        std::atomic<std::size_t> subgoalSteps_{0};
        std::atomic<double> inferenceTime_{0.0};
        std::vector<data::Pose> rollout_;
        std::string outcome_{"none"};
    };

    template <class SearchPlanner>
    template <class World>
    RolloutPlanner<SearchPlanner>::RolloutPlanner(const ompl::base::SpaceInformationPtr &si, World world,
                                                  const std::string &name, bool se2)
      : SearchPlanner(si, std::move(world)), se2_(se2)
    {
        using Self = RolloutPlanner<SearchPlanner>;
        this->setName(name);
        this->specs_.optimizingPaths = false;  // a reactive policy: no cost guarantee
        this->params().remove("weight");        // the search's weight does not apply
        this->template declareParam<std::string>("model", this, &Self::setModel, &Self::getModel);
        this->template declareParam<int>("max_steps", this, &Self::setMaxSteps, &Self::getMaxSteps, "0:1:100000");
        this->template declareParam<bool>("subgoals", this, &Self::setSubgoals, &Self::getSubgoals, "0,1");
        this->template declareParam<bool>("valid_actions_only", this, &Self::setValidActionsOnly,
                                          &Self::getValidActionsOnly, "0,1");
        this->template declareParam<int>("inference_threads", this, &Self::setInferenceThreads,
                                         &Self::getInferenceThreads, "1:1:64");
        this->addPlannerProgressProperty("steps INTEGER", [this] { return std::to_string(getSteps()); });
        this->addPlannerProgressProperty("network calls INTEGER",
                                         [this] { return std::to_string(getNetworkCallsMade()); });
        this->addPlannerProgressProperty("inference time REAL", [this] { return ompl::toString(getInferenceTime()); });
    }
}  // namespace avin::planning
