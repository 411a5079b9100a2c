#pragma once
// Internal header (includes Torch): the 2D planning networks VIN, HVIN and AVIN-2D as LibTorch
// modules behind one type-erased base, PlanningNetwork (AVIN-SE2, the same base with a start
// heading and 10 actions, is in avin_se2.h). Users and the OMPL layer see only the
// Torch-free NetworkConfig; training, serialization and rollout build on this header.
//
// Inputs: occupancy [B, 1, S, S] (1 = obstacle; cells outside the world already 1) and goal
// [B, 1, S, S] (1 at the goal cell), float. The robot is at tensor index [b, 0, S/2, S/2]
// (rows = y, cols = x: plain array indices). Output: logits [B, 8] over the 8 moves; the order of
// the moves is the dataset's (the network only learns it).
//
// Every network ends with the paper's reactive policy: a fully connected layer (no bias, as VIN)
// over the 3 x 3 state values around the robot in the finest final value map, row-major
// (row S/2-1 .. S/2+1, then col), i.e. the start state and its 8 neighbours.
#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "avin/learning/network_config.h"

namespace avin::learning
{
    /// Named intermediate tensors of one forward pass (tests, visualisation, debugging). Only
    /// filled when a trace is asked for, so the normal forward pays nothing.
    struct ForwardTrace
    {
        std::map<std::string, torch::Tensor> stages;

        bool has(const std::string &stage) const
        {
            return stages.count(stage) != 0;
        }
        /// Throws std::out_of_range naming the stage when it was not recorded.
        const torch::Tensor &at(const std::string &stage) const;
    };

    struct NetworkOutput
    {
        NetworkOutput() = default;
        NetworkOutput(torch::Tensor logitsIn, torch::Tensor valuesIn, std::vector<torch::Tensor> orientedValuesIn = {})
          : logits(std::move(logitsIn)), values(std::move(valuesIn)), orientedValues(std::move(orientedValuesIn))
        {
        }

        torch::Tensor logits;  ///< [B, 8] (AVIN-SE2: [B, 10])
        /// Final state values: VIN and HVIN [B, 1, S, S] (the finest level), AVIN [B, L, s, s]
        /// (channel l-1 = Level-l, each in its own frame); AVIN-SE2: the same [B, L, s, s], each
        /// cell holding the max over that level's orientations (the best heading).
        torch::Tensor values;
        /// AVIN-SE2 only: the final values per level with their orientation axis,
        /// [B, O_l, s, s] for level l (index l-1).
        std::vector<torch::Tensor> orientedValues;
    };

    /// Base of the three networks. Module::name() is the architecture name ("VIN", "HVIN",
    /// "AVIN2D").
    class PlanningNetworkImpl : public torch::nn::Module
    {
    public:
        /// Validates @p config (avin::InputError) and checks it has the arch of the subclass.
        PlanningNetworkImpl(const NetworkConfig &config, NetworkConfig::Arch arch);
        ~PlanningNetworkImpl() override = default;

        /// Logits [B, 8].
        torch::Tensor forward(const torch::Tensor &occupancy, const torch::Tensor &goal)
        {
            return run(occupancy, goal, nullptr).logits;
        }
        /// Logits [B, numActions] with the start heading per sample (int64 [B]; the 2D networks
        /// ignore it, AVIN-SE2 needs it).
        torch::Tensor forward(const torch::Tensor &occupancy, const torch::Tensor &goal, const torch::Tensor &heading)
        {
            return run(occupancy, goal, heading, nullptr).logits;
        }

        /// Logits and final values; records the named stages into @p trace when it is not null.
        /// (AVIN-SE2 throws avin::InputError here: it needs the start heading.)
        virtual NetworkOutput run(const torch::Tensor &occupancy, const torch::Tensor &goal,
                                  ForwardTrace *trace = nullptr) = 0;
        /// The same with the start heading per sample (int64 [B], 0 .. numOrientations-1). The
        /// 2D networks ignore @p heading (it may be undefined).
        virtual NetworkOutput run(const torch::Tensor &occupancy, const torch::Tensor &goal, const torch::Tensor &heading,
                                  ForwardTrace *trace)
        {
            (void)heading;
            return run(occupancy, goal, trace);
        }

        /// run() with a fresh trace; the logits are stage "logits".
        ForwardTrace trace(const torch::Tensor &occupancy, const torch::Tensor &goal);
        ForwardTrace trace(const torch::Tensor &occupancy, const torch::Tensor &goal, const torch::Tensor &heading);

        /// True when run() needs the start heading (AVIN-SE2).
        bool needsHeading() const
        {
            return config_.isSE2();
        }

        const NetworkConfig &config() const
        {
            return config_;
        }
        /// Number of scalar parameters.
        std::int64_t parameterCount() const;
        /// The config as key -> value (NetworkConfig::describe()).
        std::map<std::string, std::string> describe() const
        {
            return config_.describe();
        }

    protected:
        /// Throws avin::InputError unless both inputs are floating [B, 1, S, S] with the same
        /// shape.
        void checkInputs(const torch::Tensor &occupancy, const torch::Tensor &goal) const;

        NetworkConfig config_;
    };
    TORCH_MODULE(PlanningNetwork);

    /// The network @p config describes, freshly initialised from the global Torch RNG
    /// (torch::manual_seed makes it deterministic). Throws avin::InputError for invalid configs.
    PlanningNetwork makeNetwork(const NetworkConfig &config);

    /// The 3 x 3 block of @p values [B, C, H, W] (channel @p channel) around (H/2, W/2),
    /// flattened row-major to [B, 9]: the reactive policy's input.
    torch::Tensor centreNeighbourhood(const torch::Tensor &values, std::int64_t channel = 0);

    /// Building blocks shared by the AVIN networks (networks.cpp).
    namespace detail
    {
        /// V = max over the Q channels of [B, C * A, H, W] viewed as [B, C, A, H, W] -> [B, C, H, W],
        /// with a float-only backward (split evenly between tied maxima).
        torch::Tensor maxOverActions(const torch::Tensor &q, std::int64_t groups, std::int64_t actions);
        /// A 3x3 convolution of a map with few input channels (the Bellman update), on CPU through
        /// ATen's native im2col path (faster than oneDNN here, mostly in the backward pass).
        torch::Tensor valueConv(const torch::Tensor &values, const torch::Tensor &weight, std::int64_t padding);
        /// A raw 3x3 Bellman kernel [out, in, 3, 3] with the default Conv2d init.
        torch::Tensor defaultInitKernel(int out, int in);
        /// The central side x side crop of [B, C, H, W].
        torch::Tensor centreCrop(const torch::Tensor &map, std::int64_t side);
        /// floor(value / 2) for negative values too.
        std::int64_t floorDiv2(std::int64_t value);
        /// "[a, b, c]".
        std::string shapeText(const torch::Tensor &tensor);
    }  // namespace detail

    /// Value iteration network (Tamar et al.). Reward: conv 3x3 (2 -> features, bias), conv 1x1
    /// (features -> 1, no bias). VI: K updates Q = conv3x3([R, V]) (pad 1, A_q channels, no
    /// bias), V = max_a Q, from V = 0. Transition kernel zero-initialised (authors' code).
    class VinImpl : public PlanningNetworkImpl
    {
    public:
        explicit VinImpl(const NetworkConfig &config);
        using PlanningNetworkImpl::run;
        NetworkOutput run(const torch::Tensor &occupancy, const torch::Tensor &goal,
                          ForwardTrace *trace = nullptr) override;

    private:
        torch::nn::Conv2d hidden_{nullptr};
        torch::nn::Conv2d reward_{nullptr};
        torch::Tensor qReward_;     ///< [A, 1, 3, 3]: the reward half of the Bellman kernel
        torch::Tensor transition_;  ///< [A, 1, 3, 3]: the value half
        torch::nn::Linear policy_{nullptr};
    };
    TORCH_MODULE(Vin);

    /// Hierarchical VIN (Tamar et al.'s appendix). Level l (1 = finest) sees the input
    /// average-pooled 2^(l-1) times and has its own reward convs and Bellman kernels, all levels
    /// covering the whole window. K updates on the coarsest level from V = 0; then, level by
    /// level, V is up-sampled (nearest) as the initial value of the next finer level, which gets
    /// refineIterations updates.
    class HvinImpl : public PlanningNetworkImpl
    {
    public:
        explicit HvinImpl(const NetworkConfig &config);
        using PlanningNetworkImpl::run;
        NetworkOutput run(const torch::Tensor &occupancy, const torch::Tensor &goal,
                          ForwardTrace *trace = nullptr) override;

    private:
        std::vector<torch::nn::Conv2d> hidden_;  ///< per level, 2 -> features, 3x3
        std::vector<torch::nn::Conv2d> reward_;  ///< per level, features -> 1, 1x1
        std::vector<torch::Tensor> qReward_;     ///< per level [A, 1, 3, 3]
        std::vector<torch::Tensor> transition_;  ///< per level [A, 1, 3, 3], zero init
        torch::nn::Linear policy_{nullptr};
    };
    TORCH_MODULE(Hvin);

    /// AVIN's inter-level padding, vectorised: index tensors built once at construction, so a
    /// forward pass does a few gathers and pools per iteration and no per-cell work.
    ///
    /// Alignment: level l's cell (i, j) lies in level l+1's cell (m + floor(i/2), m + floor(j/2)),
    /// m = s/4. A padded map has s+2 cells per side; padded index p stands for level index p-1,
    /// so the ring (p = 0 or s+1, likewise q) lies in the coarse cells m-1 .. s-m, just outside
    /// level l's block [m, s-m). Edge coarse cells feed two ring cells, corner cells one.
    class LevelPadding
    {
    public:
        LevelPadding(int levelSize, int levels);

        int levelSize() const
        {
            return s_;
        }
        int levels() const
        {
            return levels_;
        }

        /// @p rewards[l]: level l+1's reward [B, F, s, s] -> [B, F, s+2, s+2]. The ring of each
        /// level holds the mean over all features of the next level's coarse cell at that place
        /// (the same value in every feature channel); the top level's ring is zero.
        std::vector<torch::Tensor> padRewards(const std::vector<torch::Tensor> &rewards) const;

        /// Fine -> coarse: [B, L, s, s] -> [B, L, s, s] where level l+1's block [m, s-m) is the
        /// 2x2 max-pool of level l, from Level-1 upwards (so Level-3 sees Level-1 through the
        /// already updated Level-2, as in the authors' code).
        torch::Tensor exchangeValues(const torch::Tensor &values) const;

        /// Coarse -> fine: [B, L, s, s] -> [B, L, s+2, s+2], each level's ring holding the next
        /// level's value at that place (one channel: no mean); the top level's ring is zero.
        torch::Tensor padValues(const torch::Tensor &values) const;

        /// padValues(exchangeValues(v)) in one pass (one gather for all levels).
        torch::Tensor exchangeAndPad(const torch::Tensor &values) const;

    private:
        torch::Tensor gatherPadded(const std::vector<torch::Tensor> &levelValues, std::int64_t batch) const;

        int s_;
        int levels_;
        int m_;
        torch::Tensor ringIndex_;   ///< [(s+2)^2] into [coarse s*s | zero slot]
        torch::Tensor valueIndex_;  ///< [L (s+2)^2] into [L s*s | zero slot]
        torch::Tensor blockMask_;   ///< [s, s] bool: true in the block [m, s-m)^2
    };

    /// AVIN-2D, as the paper's figures specify (see reference/paper-spec.md):
    /// - abstraction: level l >= 2 map = conv 3x3 (pad 1) + max-pool 2x2 of level l-1's full map,
    ///   centre-cropped to s x s; goals max-pooled only; Level-1 = the central crop.
    /// - reward: H'_l = conv 3x3 ([map_l, goal_l] -> features); H_1 = H'_1, for l >= 2
    ///   H_l = conv 1x1 ([H'_l, D_{l-1}] -> features) with D_{l-1} = conv 3x3 + max-pool 2x2 of
    ///   H_{l-1}, zero-padded into [m, s-m); R_l = conv 1x1 (H_l -> F_l, no bias). Linear, as VIN.
    /// - VI: per level Q_l = conv 3x3 (pad 0) over [padded R_l, padded V_l], V_l = max over the
    ///   A_q channels; K updates from V = 0, all levels in lockstep, values exchanged between
    ///   levels (LevelPadding) before every update but the first. The value-transition kernel is
    ///   shared by all levels or per level (config), zero-initialised as in the authors' code.
    /// - policy: FC over Level-1's final 3 x 3 values around the centre.
    class Avin2dImpl : public PlanningNetworkImpl
    {
    public:
        explicit Avin2dImpl(const NetworkConfig &config);
        using PlanningNetworkImpl::run;
        NetworkOutput run(const torch::Tensor &occupancy, const torch::Tensor &goal,
                          ForwardTrace *trace = nullptr) override;

        const LevelPadding &padding() const
        {
            return padding_;
        }

    private:
        /// Channels of level l's abstraction map (1-based l): 1 (occupancy) for Level-1.
        int mapChannels(int level) const;

        std::vector<torch::nn::Conv2d> abstraction_;  ///< levels 2..L: conv 3x3, then max-pool
        std::vector<torch::nn::Conv2d> hidden_;       ///< levels 1..L: H'_l
        std::vector<torch::nn::Conv2d> down_;         ///< levels 1..L-1: D_l's conv 3x3
        std::vector<torch::nn::Conv2d> fuse_;         ///< levels 2..L: conv 1x1 2 features -> features
        std::vector<torch::nn::Conv2d> reward_;       ///< levels 1..L: R_l
        std::vector<torch::Tensor> qReward_;          ///< levels 1..L: [A, F_l, 3, 3]
        /// Shared: [A, 1, 3, 3]; per level: [L A, 1, 3, 3] (level l's block at rows l A ..).
        torch::Tensor transition_;
        torch::nn::Linear policy_{nullptr};
        LevelPadding padding_;
    };
    TORCH_MODULE(Avin2d);
}  // namespace avin::learning
