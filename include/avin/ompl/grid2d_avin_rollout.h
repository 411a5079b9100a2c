#pragma once
// Grid2DAVINRollout: a 2D planning network (AVIN-2D, VIN, HVIN) rolled out on the 2D grid world, as
// an OMPL planner. Torch-free header (the network sits behind avin::learning::Model).
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "avin/data/dataset.h"
#include "avin/ompl/grid2d_astar.h"

namespace avin::learning
{
    class Model;
}  // namespace avin::learning

namespace avin::planning
{
    /**
       @anchor gGrid2DAVINRollout
       @par Short description
       The paper's 2D experiments through OMPL: from the start cell, every step builds the
       robot-centred window of the grid (cells outside the map are obstacles; the goal map holds 1
       at the goal cell), runs the network once (batch 1) and moves to the neighbour its action
       names (search::MOVE_DX / MOVE_DY; diagonals never cut corners, as the datasets' expert). A move
       into an obstacle or off the map is not applied: the rollout stops with an approximate
       solution.

       A goal outside the S x S window is replaced by a subgoal: the window cell with the least
       obstacle-aware 2D cost-to-go to the goal cell (one Dijkstra per query, recomputed per step;
       parameter `subgoals`, off = an empty goal map as data::rollout shows).

       The rollout stops at the goal cell (the exact goal state is then joined as in Grid2DAStar), or
       with an approximate solution ending at the visited cell nearest to the goal state after
       `max_steps` actions (0 = 4 x (map width + height)), an invalid move, a revisited cell (the
       window depends only on the cell, so a deterministic policy would cycle forever), or when the
       termination condition (polled after every network call) is true.

       The problem, anchors, joins, goal types, solution path and planner data are Grid2DAStar's;
       its `corner_cutting` and `weight` parameters do not apply and are not declared
       (expansions = network calls, search time = rollout time).

       Parameters: model (an AVIN-2D, VIN or HVIN model file, loaded at setup(); an AVIN-SE2 model
       makes setup() fail and solve() return CRASH), max_steps, subgoals, inference_threads
       (LibTorch intra-op threads, process-wide, set at each solve(); default 1). Progress: steps,
       network calls, inference time.

       @par External documentation
       D. Schleich, T. Klamt, S. Behnke, Value Iteration Networks on Multiple Levels of Abstraction,
       RSS 2019. A. Tamar, Y. Wu, G. Thomas, S. Levine, P. Abbeel, Value Iteration Networks, NIPS 2016.
    */
    /** \brief A 2D planning network rolled out on the 8-connected grid world */
    class Grid2DAVINRollout : public Grid2DAStar
    {
    public:
        /** \brief Constructor; @p grid may be null (then taken from the validity checker). */
        explicit Grid2DAVINRollout(const ompl::base::SpaceInformationPtr &si, GridPtr grid = nullptr);
        ~Grid2DAVINRollout() override;

        /** \brief Grid2DAStar's setup, then loads and checks the model (never throws: errors make
            solve() return CRASH). */
        void setup() override;
        void clear() override;
        void getPlannerData(ompl::base::PlannerData &data) const override;

        /** \brief The 2D model file (AVIN-2D, VIN, HVIN); loaded at the next setup(). */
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
        /** \brief The cells the last rollout visited (h = 0), start anchor first; after an oscillation
            the repeated cell is the last. The solution's grid part is a prefix. */
        const std::vector<data::Pose> &getRollout() const
        {
            return rollout_;
        }
        /** \brief Why the last rollout ended: none | goal | collision | step_limit | oscillation | terminated. */
        std::string getRolloutOutcome() const
        {
            return outcome_;
        }

    protected:
        /** \brief The rollout in place of Grid2DAStar's search (anchors, goal joins and the path
            come from Grid2DAStar::solveImpl). */
        GridOutcome searchGrid(const GridQuery &query) override;
        void beginQuery() override;

        std::string modelPath_;
        std::string loadedModelPath_;
        std::shared_ptr<const learning::Model> model_;
        int maxSteps_{0};
        bool subgoals_{true};
        int inferenceThreads_{1};

        std::atomic<std::size_t> steps_{0};
        std::atomic<std::size_t> networkCalls_{0};
        std::atomic<std::size_t> subgoalSteps_{0};
        std::atomic<double> inferenceTime_{0.0};
        std::vector<data::Pose> rollout_;
        std::string outcome_{"none"};
    };

    /** \brief Shared pointer to a Grid2DAVINRollout. */
    using Grid2DAVINRolloutPtr = std::shared_ptr<Grid2DAVINRollout>;
}  // namespace avin::planning
