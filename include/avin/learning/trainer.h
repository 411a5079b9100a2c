#pragma once
// Training of the planning networks (the paper's protocol): RMSprop, fixed or cyclic (cosine, warm
// restarts) learning rate, sub-paths resampled every epoch, cross-entropy weighted by inverse action
// frequencies, validation at chosen epochs with the best model kept, resumable checkpoints.
#include <cstdint>
#include <functional>
#include <string>

#include "avin/learning/network_config.h"

namespace avin::learning
{
    struct TrainOptions
    {
        std::string trainSet;       ///< dataset file (.avds)
        std::string validationSet;  ///< dataset file; "" = no validation
        std::string output;         ///< model file to write (the best validated model); card at output + ".json"
        std::string checkpoint;     ///< checkpoint file ("" = output + ".ckpt")
        bool resume{true};          ///< continue from the checkpoint when it exists
        NetworkConfig network;
        std::uint64_t seed{1};
        int epochs{100};              ///< upper bound on epochs
        double cpuBudgetSeconds{0};   ///< stop after this much process CPU time (0 = none), across resumes
        int batchSize{128};
        double learningRate{1e-3};
        std::string schedule{"fixed"};  ///< fixed | cyclic
        int cycleEpochs{48};            ///< cyclic: first cycle length
        double cycleGrowth{1.5};        ///< cyclic: each next cycle this much longer
        double cycleDecay{0.95};        ///< cyclic: each next cycle's initial lr this much lower
        double minLearningRate{1e-4};   ///< cyclic: cosine floor
        bool resetOptimizerOnRestart{true};
        int validateEvery{5};         ///< epochs; validation also runs at the end
        int validationEnvironments{200};  ///< of the validation set (0 = all)
        double checkpointMinutes{5.0};
        int threads{2};
        std::string device{"cpu"};  ///< cpu | cuda
        bool progress{true};        ///< a progress line on stderr
        std::string dataDescription;  ///< free text for the model card (dataset kind, seed)
        /// A model file whose weights start the run instead of a fresh initialisation (fine-tuning):
        /// same architecture, and every parameter of the same name and shape (a config that only
        /// changes fixed parts, e.g. AVIN-SE2's footprint_context, qualifies). Used only when the
        /// run does not resume from a checkpoint; recorded in the model card.
        std::string initWeights;
        /// Weight averaging (beyond the paper, 0 = off): after every optimiser step an exponential
        /// moving average of the weights, avg = d avg + (1 - d) w, starting from the initial weights.
        /// Validation, the model file and hence the shipped model use the average; training goes
        /// on from the raw weights. Kept in the checkpoint. d in [0, 1).
        double weightAverageDecay{0};
        /// Invalid-action loss (beyond the paper, 0 = off): adds lambda x (-log of the probability
        /// the network gives the actions whose motion is valid from the sample's pose, by the
        /// dataset's own move rule) to the cross-entropy: imitation alone only ever sees the
        /// expert's action, this term also says which of the others would collide. lambda >= 0.
        double invalidActionLossWeight{0};
    };

    struct TrainSummary
    {
        int epochsDone{0};
        double bestSuccess{-1};
        double bestAccuracy{-1};
        int bestEpoch{-1};
        double cpuSeconds{0};
        double wallSeconds{0};
        double samplesPerSecond{0};
        bool stoppedByBudget{false};
    };

    /** Trains; writes the model, its card and checkpoints. Throws avin::Error on bad input. */
    TrainSummary train(const TrainOptions &options);

    /** The learning rate of epoch @p epoch (0-based) under @p options' schedule, and whether a
     *  new cycle (warm restart) starts at that epoch. */
    double scheduledLearningRate(const TrainOptions &options, int epoch, bool *restart = nullptr);
}  // namespace avin::learning
