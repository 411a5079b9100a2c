#pragma once
// AVINRollout: the pure AVIN-SE2 policy on the SE(2) footprint lattice, as an OMPL planner.
// Torch-free header (the network sits behind avin::learning::Model).
#include <memory>

#include "avin/ompl/lattice_astar.h"
#include "avin/ompl/rollout_planner.h"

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
    class AVINRollout : public RolloutPlanner<LatticeAStar>
    {
    public:
        /** \brief Constructor; @p world may be null (then taken from the validity checker in setup()). */
        explicit AVINRollout(const ompl::base::SpaceInformationPtr &si, FootprintWorldPtr world = nullptr);
        ~AVINRollout() override;

        /** \brief LatticeAStar's setup, then loads and checks the model (never throws: errors make
            solve() return CRASH). */
        void setup() override;

    protected:
        /** \brief The rollout in place of the lattice search. */
        LatticeOutcome searchLattice(const LatticeQuery &query) override;
    };

    /** \brief Shared pointer to an AVINRollout. */
    using AVINRolloutPtr = std::shared_ptr<AVINRollout>;
}  // namespace avin::planning
