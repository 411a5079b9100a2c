#pragma once
// Robot-centred windows and policy rollouts, Torch-free: the network enters as a callback, so the
// rollout rules (collision, step limit, oscillation) are tested with any policy, e.g. the expert.
//
// Window geometry: an S x S window centred on the robot, the robot at window cell (S/2, S/2);
// window cell (row r, col c) shows world cell (x - S/2 + c, y - S/2 + r). Cells outside the world
// are obstacles. The goal map holds 1 at the goal (2D) or goal heading + 1 (SE(2)) when the goal
// lies in the window, else it is all zero.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "avin/data/dataset.h"
#include "avin/grid/occupancy_grid.h"

namespace avin::data
{
    /** B windows, row-major [B][S][S] floats, ready to wrap as [B, 1, S, S] tensors. */
    struct WindowBatch
    {
        int size{0};
        int batch{0};
        std::vector<float> occupancy;
        std::vector<float> goal;
        std::vector<int> heading;  ///< start heading per window (SE(2); 0 in 2D)
        /** Optional action mask, [B][numActions], 1 = the policy may choose it. Empty (what resize
         *  leaves) = every action. A window whose row allows nothing is left unmasked, so the caller's
         *  motion check sees the policy's own choice fail. */
        std::vector<std::uint8_t> allowed;
        void resize(int windowSize, int batchSize);
        float *occupancyAt(int b)
        {
            return occupancy.data() + static_cast<std::size_t>(b) * size * size;
        }
        float *goalAt(int b)
        {
            return goal.data() + static_cast<std::size_t>(b) * size * size;
        }
    };

    /** Writes the robot-centred window of @p map around @p robot (goal @p goal) into slot b. */
    void fillWindow(const grid::OccupancyGrid &map, const Pose &robot, const Pose &goal, bool se2, WindowBatch &out, int b);

    /** True when @p goal lies inside the @p windowSize window that fillWindow centres on @p robot
     *  (otherwise the window's goal map is empty). */
    bool goalInWindow(const Pose &robot, const Pose &goal, int windowSize);

    /** How often a robot-centred policy can see its goal: the share of the dataset's tasks whose
     *  goal is in the window at the start, and at every pose of the expert path (an upper bound on
     *  the success of any window-only policy that follows the expert). */
    struct GoalVisibility
    {
        std::size_t tasks{0};
        double atStart{0};
        double alongExpertPath{0};
    };
    GoalVisibility goalVisibility(const Dataset &ds, int windowSize);

    /** Chooses one action per window (2D: 0..7; SE(2): 0..9). */
    using BatchPolicy = std::function<void(WindowBatch &windows, std::vector<int> &actions)>;

    struct RolloutTask
    {
        const grid::OccupancyGrid *map{nullptr};
        Pose start;
        Pose goal;
        int maxSteps{0};        ///< the success limit: 2 x the expert's number of actions
        double optimalCost{0};  ///< expert cost (cells)
    };

    enum class RolloutOutcome
    {
        Success,
        Collision,    ///< moved into an obstacle, off the map, or cut a corner
        StepLimit,    ///< more than maxSteps actions
        Oscillation,  ///< revisited a state: a deterministic policy would loop forever
    };
    const char *outcomeName(RolloutOutcome o);

    struct RolloutResult
    {
        RolloutOutcome outcome{RolloutOutcome::StepLimit};
        std::vector<Pose> path;  ///< visited poses, start first
        double cost{0.0};        ///< cells (turns at the lattice turn cost)
        int steps{0};
        int refusedAction{-1};  ///< Collision: the action whose motion check failed (from path.back())
        bool success() const
        {
            return outcome == RolloutOutcome::Success;
        }
    };

    struct RolloutOptions
    {
        int windowSize{32};
        bool se2{false};
        int numHeadings{16};
        double turnCost{0.0};     ///< SE(2): cost of one turn in cells
        int maxBatch{256};        ///< tasks advanced in lockstep per policy call
        bool cornerCutting{false};  ///< 2D: a diagonal may pass between two blocked orthogonal cells
        /** Valid-action masking (beyond the paper, whose rollout fails on the first invalid action):
         *  the policy chooses among the actions whose motion is valid from the current pose (the
         *  same checks as the collision test), so a rollout collides only when no action is valid. */
        bool validActionsOnly{false};
        /** SE(2): checks a motion from a valid pose (poseValid of the target included). Required when se2. */
        std::function<bool(const grid::OccupancyGrid &, const Pose &, int action)> motionValid;
    };

    /** Whether @p action from @p robot is a valid motion under @p options: SE(2) options.motionValid,
     *  2D the grid move rule with options.cornerCutting (cells outside the map are occupied). The
     *  rollout's collision test. */
    bool actionValid(const grid::OccupancyGrid &map, const Pose &robot, int action, const RolloutOptions &options);

    /** Sets slot b's row of out.allowed (sized for out.batch windows, other rows allowed) to the
     *  actions that are actionValid from @p robot. */
    void allowValidActions(const grid::OccupancyGrid &map, const Pose &robot, const RolloutOptions &options,
                           WindowBatch &out, int b);

    /** Rolls out @p policy on every task, re-building each robot-centred window after every step. */
    std::vector<RolloutResult> rollout(const std::vector<RolloutTask> &tasks, const BatchPolicy &policy,
                                       const RolloutOptions &options);

    /** The pose after @p action (no validity check). */
    Pose applyAction(const Pose &p, int action, bool se2, int numHeadings);
}  // namespace avin::data
