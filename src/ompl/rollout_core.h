#pragma once
// Internal: the policy rollout shared by AVINRollout (SE(2) footprint lattice) and Grid2DAVINRollout
// (the 2D grid world). The planners own the OMPL side (anchors, exact joins, solution paths); this
// core owns what happens between the start anchor and the end of the rollout: subgoal selection,
// the robot-centred window, batch-1 inference, the lattice/grid move, and the stop rules.
#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avin/data/rollout.h"
#include "avin/grid/occupancy_grid.h"

namespace avin::learning
{
    class Model;
}  // namespace avin::learning

namespace avin::search
{
    class SE2LatticeEnvironment;
}  // namespace avin::search

namespace avin::planning::detail
{
    /** Why a rollout ended. */
    enum class RolloutStop
    {
        None,         ///< no rollout ran (yet)
        Goal,         ///< reached the goal pose (cell; SE(2): cell and heading)
        Collision,    ///< the policy chose a move whose grid/lattice motion is invalid (not applied)
        StepLimit,    ///< maxSteps actions without reaching the goal
        Oscillation,  ///< a pose was revisited: the deterministic policy would cycle forever
        Stalled,      ///< RolloutQuery::progress did not improve for stallSteps actions
        Terminated    ///< the planner termination condition became true after a network call
    };
    /** "none", "goal", "collision", "step_limit", "oscillation", "stalled", "terminated". */
    const char *rolloutStopName(RolloutStop stop);

    /** Where the rollout publishes its live counters (the planners' progress properties). */
    struct RolloutCounters
    {
        std::atomic<std::size_t> *steps{nullptr};         ///< actions chosen (a rejected one included)
        std::atomic<std::size_t> *networkCalls{nullptr};  ///< Model::act calls
        std::atomic<std::size_t> *subgoalSteps{nullptr};  ///< calls whose window showed a subgoal
        std::atomic<double> *inferenceTime{nullptr};      ///< seconds inside Model::act
    };

    /** One rollout query, in cells and heading indices. */
    struct RolloutQuery
    {
        /** What the network sees (cells outside it are obstacles in the window). */
        const grid::OccupancyGrid *map{nullptr};
        data::Pose start;
        data::Pose goal;
        bool se2{false};
        int numHeadings{1};
        /** Actions before the rollout gives up (>= 1). */
        int maxSteps{1};
        /** Obstacle-aware 2D cost-to-go to the goal cell per map cell (row-major, map width x height,
         *  infinity = unreachable). Null: no subgoals (a goal outside the window leaves the goal map
         *  empty, as data::rollout does). */
        const std::vector<double> *costToGo{nullptr};
        /** SE(2): the heading of a subgoal at cell (x, y). Null: the goal's heading. */
        std::function<int(int, int)> subgoalHeading;
        /** Whether @p action from the (valid) pose is a valid motion. Required. */
        std::function<bool(const data::Pose &, int action)> motionValid;
        /** Polled after every network call; true ends the rollout (RolloutStop::Terminated). */
        std::function<bool()> stop;
        /** Optional: an estimate of a pose's cost-to-go. With stallSteps > 0 the rollout stops
         *  (RolloutStop::Stalled) once the least estimate seen has not decreased for stallSteps
         *  actions in a row (a policy that wanders without getting closer). */
        std::function<double(const data::Pose &)> progress;
        int stallSteps{0};
        /** Valid-action masking: the network chooses among the actions q.motionValid accepts (a
         *  collision then means no action was valid). Off: the paper's pure rollout. */
        bool validActionsOnly{false};
    };

    /** What one rollout did. */
    struct RolloutTrace
    {
        /** Visited poses, start first. After an oscillation the repeated pose is the last one. */
        std::vector<data::Pose> poses;
        /** The applied actions (poses.size() - 1 of them). */
        std::vector<int> actions;
        RolloutStop stop{RolloutStop::None};
        /** Collision: the action the policy chose (not applied); else -1. */
        int rejectedAction{-1};
    };

    using data::goalInWindow;  // whether data::fillWindow shows @p goal in the window around @p robot

    /** The cell of the S x S window around @p robot (inside the map) with the least finite
     *  @p costToGo; ties go to the first in row-major window order. False if no such cell. */
    bool selectSubgoal(const std::vector<double> &costToGo, int width, int height, const data::Pose &robot,
                       int windowSize, int &x, int &y);

    /** Rolls @p model out from q.start: each step fills the robot-centred window (the goal, or the
     *  subgoal when the goal is outside the window and q.costToGo is given), runs Model::act at batch
     *  1 (with q.validActionsOnly, masked to the valid motions), polls q.stop, and applies the action
     *  when q.motionValid accepts it. Stops on the goal, an invalid motion, q.maxSteps actions, a revisited pose, no progress for q.stallSteps actions
     *  (when q.progress is set), or q.stop (see RolloutStop). The order of the checks after a move
     *  (goal, step limit, revisit) is data::rollout's; the stall check comes last.
     *  @throws avin::Error on an action outside the model's range. */
    RolloutTrace runRollout(const learning::Model &model, const RolloutQuery &q, const RolloutCounters &counters);

    /** The SE(2) lattice rollout of AVINRollout and of AVINGuidedSearch's repair mode, from lattice
     *  state @p startId to the pose (@p goalX, @p goalY, @p goalHeading): the network sees @p windowMap;
     *  with @p subgoals, goals outside the window are replaced by the window cell with the least
     *  dijkstra2d cost-to-go, shown with the valid heading nearest to the goal heading. The motions
     *  are @p env's. Sets @p fieldSeconds to the time spent on the cost-to-go field. */
    RolloutTrace runLatticeRollout(const learning::Model &model, const search::SE2LatticeEnvironment &env,
                                   const grid::OccupancyGrid &windowMap, int startId, int goalX, int goalY,
                                   int goalHeading, int maxSteps, bool subgoals, std::function<bool()> stop,
                                   const RolloutCounters &counters, double &fieldSeconds,
                                   std::function<double(const data::Pose &)> progress = {}, int stallSteps = 0,
                                   bool validActionsOnly = false);

    /** Loads a model file for a rollout planner and checks its kind: @p se2 needs an AVIN-SE2
     *  network, otherwise a 2D one (AVIN-2D, VIN, HVIN). @throws std::runtime_error with a message
     *  naming the planner, the file and what is wrong. */
    std::shared_ptr<const learning::Model> loadRolloutModel(const std::string &planner, const std::string &path,
                                                            bool se2);

    /** Checks that an AVIN-SE2 @p model fits @p env: the same number of orientations as the lattice
     *  has headings (@throws std::runtime_error naming @p path otherwise). A different cell size only
     *  warns, under @p planner's name: the footprint transform then does not match the robot. */
    void checkLatticeModel(const std::string &planner, const std::string &path, const learning::Model &model,
                           const search::SE2LatticeEnvironment &env, double cellSize);

    /** The default step limit: 4 x (width + height). */
    int defaultMaxSteps(int width, int height);

    /** Range checks of the shared parameters; @throws std::invalid_argument (so
     *  ParamSet::setParam returns false). */
    void checkMaxSteps(const std::string &planner, int maxSteps);
    void checkInferenceThreads(const std::string &planner, int threads);
}  // namespace avin::planning::detail
