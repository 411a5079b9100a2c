#pragma once
// AVINRollout: the pure AVIN-SE2 policy on the SE(2) footprint lattice, as an OMPL planner.
// Torch-free header (the network sits behind avin::learning::Model).
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "avin/data/dataset.h"
#include "avin/ompl/lattice_astar.h"

namespace avin::learning
{
    class Model;
}  // namespace avin::learning

namespace avin::planning
{
    /**
       @anchor gAVINRollout
       @par Short description
       The AVIN-SE2 network as a reactive planner: from the start anchor, every step builds the
       robot-centred window (FootprintWorld::grid, cells outside the map are obstacles; the goal map
       holds goal heading + 1 at the goal cell), runs the network once (batch 1) and applies its
       action on the lattice: moves 0..7 (world-frame translations keeping the heading) or turns
       8 (heading - 1) and 9 (heading + 1), as search::SE2LatticeEnvironment numbers them.
       An action whose lattice motion is invalid (collision, off the map) is not applied: the
       rollout stops with an approximate solution.

       Goals beyond the network's field of view (outside the S x S window) are replaced by a
       subgoal: the window cell with the least obstacle-aware 2D cost-to-go to the goal cell (one
       Dijkstra per query over the cells where some heading is valid, the relaxation of the
       dijkstra2d heuristic), shown with the valid heading nearest to the goal heading. It is
       recomputed every step (parameter `subgoals`; off = an empty goal map, as data::rollout).

       The rollout stops at the goal pose (cell and heading) — then the exact goal state is joined as
       in LatticeAStar — or, with an approximate solution ending at the visited pose nearest to the
       goal (SE(2) distance), after `max_steps` actions (0 = 4 x (map width + height)), when the
       policy picks an invalid motion, when a pose is revisited (the window depends only on the pose,
       so a deterministic policy would cycle forever: an oscillation is detected exactly, at its
       first repetition), or when the termination condition (polled after every network call) is
       true.

       Everything else is LatticeAStar's: the FootprintWorld, the start/goal anchors and their
       exact joins, goal types, the solution path and planner data. LatticeAStar's `heuristic` and
       `weight` parameters do not apply and are not declared; its progress properties keep their
       meaning in rollout terms (expansions = network calls, search time = rollout time, heuristic
       time = the cost-to-go field).

       Parameters: model (an AVIN-SE2 model file, loaded at setup(); a 2D model or a model for
       another number of headings makes setup() fail and solve() return CRASH), max_steps,
       subgoals, inference_threads (LibTorch intra-op threads, process-wide, set at each solve();
       default 1, the fastest at batch 1). Progress: steps, network calls, inference time.

       @par External documentation
       D. Schleich, T. Klamt, S. Behnke, Value Iteration Networks on Multiple Levels of Abstraction,
       RSS 2019.
    */
    /** \brief The AVIN-SE2 policy rolled out on the SE(2) footprint lattice */
    class AVINRollout : public LatticeAStar
    {
    public:
        /** \brief Constructor; @p world may be null (then taken from the validity checker in setup()). */
        explicit AVINRollout(const ompl::base::SpaceInformationPtr &si, FootprintWorldPtr world = nullptr);
        ~AVINRollout() override;

        /** \brief LatticeAStar's setup, then loads and checks the model (never throws: errors make
            solve() return CRASH). */
        void setup() override;
        void clear() override;
        void getPlannerData(ompl::base::PlannerData &data) const override;

        /** \brief The AVIN-SE2 model file; loaded at the next setup(). */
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
        /** \brief The poses the last rollout visited (cells, heading index), start anchor first; after
            an oscillation the repeated pose is the last. The solution's lattice part is a prefix. */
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
        /** \brief The rollout in place of the lattice search. */
        LatticeOutcome searchLattice(const LatticeQuery &query) override;
        /** \brief Zeroes the counters, the rollout and its outcome (clear() and every search). */
        void resetRollout();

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

    /** \brief Shared pointer to an AVINRollout. */
    using AVINRolloutPtr = std::shared_ptr<AVINRollout>;
}  // namespace avin::planning
