#pragma once
// Dataset aggregation (DAgger, Ross et al. 2011; beyond the paper): the expert relabels the states
// the network's own rollouts reach. Imitation on expert paths alone never shows the network the
// poses its mistakes lead to, which is where its rollouts collide or loop.
#include <cstddef>
#include <cstdint>
#include <functional>

#include "avin/data/dataset.h"

namespace avin::learning
{
    class Model;

    struct DaggerOptions
    {
        /// At most this many poses of each failed or suboptimal rollout become new expert tasks: the
        /// pose where the rollout ended (the colliding or looping pose), then poses off the expert's
        /// path drawn at random. >= 1.
        int statesPerTask{2};
        int maxEnvironments{0};  ///< roll out only the first N environments (0 = all)
        int threads{1};          ///< intra-op threads of the network
        int maxBatch{256};
        std::uint64_t seed{1};   ///< the draw of the off-path poses
        bool keepOriginal{true}; ///< the output holds the input's environments first
        /// Called with (rollouts done, total) after each batch of environments.
        std::function<void(std::size_t, std::size_t)> progress;
    };

    struct DaggerSummary
    {
        std::size_t rollouts{0};
        std::size_t failed{0};       ///< collision, loop or step limit
        std::size_t suboptimal{0};   ///< reached the goal at a higher cost than the expert
        std::size_t statesAdded{0};  ///< new single-task environments
        std::size_t unreachable{0};  ///< drawn poses from which the goal cannot be reached (skipped)
    };

    /** Rolls the model out on @p ds's tasks (the paper's protocol: no masking) and returns a dataset
     *  that adds, for each chosen pose p of a failed or suboptimal rollout, an environment with the
     *  same map, start p and one task to the original goal with the expert's optimal path from p
     *  (the dataset's own expert: Dijkstra on its lattice or grid, its move rule). Header fields
     *  (kind, size, footprint, corner cutting, seed) are the input's. Throws avin::Error when the
     *  dataset does not fit the model or an option is out of range. */
    data::Dataset aggregateExpertStates(const Model &model, const data::Dataset &ds, const DaggerOptions &options,
                                        DaggerSummary *summary = nullptr);
}  // namespace avin::learning
