#pragma once
// Evaluation of a trained network on a task set: the paper's metrics.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "avin/data/dataset.h"
#include "avin/learning/network_config.h"
#include "avin/data/rollout.h"
#include "avin/search/se2_lattice.h"

namespace avin::learning
{
    class Model;

    /** One task of an evaluation: where it started, what the expert and the network did first,
        how the network's rollout ended (for per-task analysis, `avin eval --tasks-csv`). */
    struct EvalTaskRecord
    {
        std::size_t environment{0};
        std::size_t task{0};  ///< index within its environment
        data::Pose start, goal;
        int expertActions{0};  ///< length of the expert's path in actions
        double optimalCost{0};
        int expertFirstAction{-1};
        int networkFirstAction{-1};
        data::RolloutOutcome outcome{data::RolloutOutcome::StepLimit};
        int steps{0};
        double cost{0};  ///< the network's path cost (meaningful for successes)
        /// Collisions only: whether the pose the refused action leads to is itself blocked (under
        /// the footprint, or off the map) - Pose - or only the motion to it (SE(2): the swept
        /// footprint; 2D: a corner cut where the world forbids it) - Motion.
        enum class Collision
        {
            None,
            Pose,
            Motion
        };
        Collision collision{Collision::None};
    };
    /// "", "pose", "motion".
    const char *collisionName(EvalTaskRecord::Collision c);

    struct EvalMetrics
    {
        std::size_t tasks{0};
        double accuracy{0};          ///< first action equals the expert's
        double success{0};           ///< goal reached, no collision, <= 2x the expert's actions
        double pathDifference{0};    ///< mean over successful paths of length/optimal - 1
        double pathDifferenceSum{0}; ///< sum(length)/sum(optimal) - 1 over successful paths (authors' form)
        double meanPlanningMs{0};    ///< batch-1 full-path rollout time per path (timed subset)
        double medianPlanningMs{0};
        std::size_t timedTasks{0};
        double peakRssMiB{0};
        std::size_t outcomes[4]{0, 0, 0, 0};  ///< per data::RolloutOutcome
        std::size_t poseCollisions{0};         ///< collisions at a blocked pose (EvalTaskRecord::Collision)
        std::size_t motionCollisions{0};       ///< collisions of the motion only
        std::vector<EvalTaskRecord> perTask;   ///< in dataset order (environment, task)
    };

    struct EvalOptions
    {
        int maxBatch{256};
        int timedTasks{200};  ///< tasks rolled out one by one at batch 1 for the timing (0 = none)
        int threads{1};
        int maxEnvironments{0};  ///< 0 = all
        /** Valid-action masking (data::RolloutOptions::validActionsOnly) for the rollouts, the
         *  timing and the first action of the accuracy. Off = the paper's protocol. */
        bool validActionsOnly{false};
    };

    /** The SE(2) lattice geometry of an SE(2) dataset (its footprint, cell size and headings), for
     *  the rollout's motion checks. Throws avin::InputError naming @p source for an unknown footprint. */
    std::shared_ptr<const search::SE2LatticeGeometry> datasetLatticeGeometry(const data::Dataset &ds,
                                                                             const std::string &source);

    /** SE(2) lattices of a dataset's maps, one per map (keyed by the map's address). */
    using MapLattices = std::map<const grid::OccupancyGrid *, std::unique_ptr<search::SE2LatticeEnvironment>>;

    /** Rollout options for @p tasks of @p ds in a @p windowSize window under the world's rules: the
     *  2D move rule (corner cutting), or for SE(2) the motion checks of a lattice of each task's map,
     *  built into @p lattices, which must outlive the options. @p source names the dataset in errors. */
    data::RolloutOptions datasetRolloutOptions(const data::Dataset &ds, const std::vector<data::RolloutTask> &tasks,
                                               int windowSize, MapLattices &lattices, const std::string &source);

    /** Task @p t of environment @p env as a rollout task (maxSteps = 2 x expert actions). */
    data::RolloutTask rolloutTask(const data::Environment &env, const data::Task &t);

    /** Tasks of a dataset as rollout tasks (rolloutTask of each). */
    std::vector<data::RolloutTask> rolloutTasks(const data::Dataset &ds, int maxEnvironments = 0);

    /** Throws avin::InputError (naming @p source) unless the dataset fits the network: 2D datasets
     *  for VIN / HVIN / AVIN-2D, SE(2) datasets with the same headings, footprint and cell size for
     *  AVIN-SE2. */
    void checkDatasetFitsNetwork(const data::Dataset &ds, const NetworkConfig &network, const std::string &source);

    EvalMetrics evaluate(const Model &model, const data::Dataset &ds, const EvalOptions &options);

    /** What datasetFromMovingAI did with the scenario lines it read. */
    struct MovingAIReport
    {
        std::size_t tasks{0};           ///< lines that became tasks
        std::size_t unreachable{0};     ///< dropped: no path under the move rule
        std::size_t trivial{0};         ///< dropped: start = goal
        std::size_t lengthMismatch{0};  ///< the expert's cost differs from the .scen optimal length
    };

    /** A MovingAI map + scenario as a 2D dataset of single-task environments, under the move rule
     *  @p cornerCutting (recorded in the dataset). The expert path is the dataset generator's (the
     *  Dijkstra tree from the start, the same tie-breaking); a task's optimal cost is the .scen
     *  optimal length when the expert agrees with it (to 1e-4 relative), else the expert's, and
     *  the disagreements are counted in @p report, as are the dropped lines. */
    data::Dataset datasetFromMovingAI(const std::string &mapPath, const std::string &scenPath, int maxTasks,
                                      bool cornerCutting, MovingAIReport *report = nullptr);
}  // namespace avin::learning
