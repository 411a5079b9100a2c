// VIN, HVIN and AVIN-2D. Speed notes (CPU, small maps, batch 128; all measured on the 2-core
// dev machine): op count and memory traffic matter as much as FLOPs, so
// - the reward half of every Bellman convolution is computed once per forward
//   (conv([R, V], [w_R, w_V]) = conv(R, w_R) + conv(V, w_V));
// - linear conv -> 1x1 conv chains are evaluated as one composed convolution (exact);
// - all AVIN levels are updated by one block-diagonal convolution per iteration, and the
//   inter-level padding is one gather over indices built at construction (no per-cell work);
// - the 1-channel value convolutions use ATen's native im2col path, the 150-channel reward
//   convolutions oneDNN in channels-last layout.
// What remains in AVIN-2D is dominated by the paper's two 150 -> 150 3x3 convolutions that
// abstract the Level-l features (~80 % of its FLOPs).
#include "networks.h"

#include <stdexcept>

#include "avin/grid/error.h"
#include "avin_se2.h"

namespace avin::learning
{
    namespace
    {
        namespace F = torch::nn::functional;

        torch::nn::Conv2d conv(int in, int out, int kernel, bool bias)
        {
            return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).padding(kernel / 2).bias(bias));
        }

        /// second(first(x)) for a conv @p first followed by a 1x1 conv @p second (weight
        /// @p secondWeight, optional @p secondBias), evaluated as one convolution with the
        /// composed kernel. Exact (no nonlinearity in between, the 1x1 conv has no padding), same
        /// parameters and gradients, but the wide intermediate map is never materialised: for
        /// VIN's 150-channel hidden layer at 32 x 32 that is a 79 MB tensor per batch of 128.
        torch::Tensor composedConv(const torch::Tensor &x, const torch::nn::Conv2d &first,
                                   const torch::Tensor &secondWeight, const torch::Tensor &secondBias)
        {
            const auto &w1 = first->weight;  // [W, Cin, k, k]
            auto w2 = secondWeight.reshape({secondWeight.size(0), secondWeight.size(1)});  // [F, W]
            auto kernel = torch::matmul(w2, w1.reshape({w1.size(0), -1})).view({w2.size(0), w1.size(1), w1.size(2), w1.size(3)});
            torch::Tensor bias = first->bias.defined() ? torch::matmul(w2, first->bias) : torch::Tensor();
            if (secondBias.defined())
                bias = bias.defined() ? bias + secondBias : secondBias;
            const std::int64_t pad = w1.size(2) / 2;  // 'same' padding, as conv() builds it
            return torch::conv2d(x, kernel, bias, 1, torch::IntArrayRef{pad, pad});
        }
    }  // namespace

    namespace detail
    {
        namespace
        {
            /// max over one dimension with amax's gradient (split evenly between tied maxima), but a
            /// float-only backward: ATen's amax backward converts its mask to int64 and back, which
            /// made it half of VIN's iteration time; this is 20-25 % faster (measured, same grads).
            struct MaxOverDim : public torch::autograd::Function<MaxOverDim>
            {
                static torch::Tensor forward(torch::autograd::AutogradContext *ctx, const torch::Tensor &q, std::int64_t dim)
                {
                    auto max = q.amax(dim, true);
                    ctx->save_for_backward({q, max});
                    ctx->saved_data["dim"] = dim;
                    return max.squeeze(dim);
                }
                static torch::autograd::variable_list backward(torch::autograd::AutogradContext *ctx,
                                                               torch::autograd::variable_list grads)
                {
                    const auto saved = ctx->get_saved_variables();
                    const std::int64_t dim = ctx->saved_data["dim"].toInt();
                    auto mask = saved[0].eq(saved[1]).to(saved[0].scalar_type());
                    auto count = mask.sum(dim, true);
                    return {mask * (grads[0].unsqueeze(dim) / count), torch::Tensor()};
                }
            };

        }  // namespace

        /// A raw Bellman kernel with the default Conv2d init (kaiming_uniform, a = sqrt(5), i.e.
        /// U(+-1/sqrt(fan_in))), for the reward half that the authors keep in a Conv2d.
        torch::Tensor defaultInitKernel(int out, int in)
        {
            torch::Tensor weight = torch::empty({out, in, 3, 3});
            torch::nn::init::kaiming_uniform_(weight, std::sqrt(5.0));
            return weight;
        }

        std::string shapeText(const torch::Tensor &tensor)
        {
            std::string text = "[";
            for (std::int64_t d = 0; d < tensor.dim(); ++d)
                text += (d ? ", " : "") + std::to_string(tensor.size(d));
            return text + "]";
        }

        /// V = max over the Q channels of [B, C * A, H, W] viewed as [B, C, A, H, W] -> [B, C, H, W].
        torch::Tensor maxOverActions(const torch::Tensor &q, std::int64_t groups, std::int64_t actions)
        {
            auto view = q.view({q.size(0), groups, actions, q.size(2), q.size(3)});
            if (!q.requires_grad())  // inference: no graph to build
                return view.amax(2);
            return MaxOverDim::apply(view, 2);
        }

        /// A 3x3 convolution of a value map with few input channels (the Bellman update). On CPU
        /// the native im2col path (thnn) is 2-3x faster than oneDNN here, mostly in the backward
        /// pass (measured: VIN 32x32 step 6 ms vs 15 ms).
        torch::Tensor valueConv(const torch::Tensor &values, const torch::Tensor &weight, std::int64_t padding)
        {
            if (values.is_cpu())
                return at::thnn_conv2d(values.contiguous(), weight.contiguous(), {3, 3}, {}, {1, 1}, {padding, padding});
            return torch::conv2d(values, weight, {}, 1, torch::IntArrayRef{padding, padding});
        }

        torch::Tensor centreCrop(const torch::Tensor &map, std::int64_t side)
        {
            const std::int64_t lo = map.size(2) / 2 - side / 2;
            return map.narrow(2, lo, side).narrow(3, lo, side);
        }

        std::int64_t floorDiv2(std::int64_t value)
        {
            return value >= 0 ? value / 2 : -((1 - value) / 2);
        }
    }  // namespace detail

    using detail::centreCrop;
    using detail::defaultInitKernel;
    using detail::floorDiv2;
    using detail::maxOverActions;
    using detail::shapeText;
    using detail::valueConv;

    // ---------------------------------------------------------------------------------------
    const torch::Tensor &ForwardTrace::at(const std::string &stage) const
    {
        auto it = stages.find(stage);
        if (it == stages.end())
            throw std::out_of_range("ForwardTrace: no stage '" + stage + "'");
        return it->second;
    }

    PlanningNetworkImpl::PlanningNetworkImpl(const NetworkConfig &config, NetworkConfig::Arch arch)
      : torch::nn::Module(archName(arch)), config_(config)
    {
        if (config.arch != arch)
            throw InputError("network config", "arch",
                             "expected " + archName(arch) + ", got " + archName(config.arch));
        config_.validate();
    }

    ForwardTrace PlanningNetworkImpl::trace(const torch::Tensor &occupancy, const torch::Tensor &goal)
    {
        ForwardTrace result;
        NetworkOutput output = run(occupancy, goal, &result);
        result.stages["logits"] = output.logits;
        return result;
    }

    ForwardTrace PlanningNetworkImpl::trace(const torch::Tensor &occupancy, const torch::Tensor &goal,
                                            const torch::Tensor &heading)
    {
        ForwardTrace result;
        NetworkOutput output = run(occupancy, goal, heading, &result);
        result.stages["logits"] = output.logits;
        return result;
    }

    std::int64_t PlanningNetworkImpl::parameterCount() const
    {
        std::int64_t count = 0;
        for (const auto &parameter : parameters())
            count += parameter.numel();
        return count;
    }

    void PlanningNetworkImpl::checkInputs(const torch::Tensor &occupancy, const torch::Tensor &goal) const
    {
        const std::int64_t S = config_.mapSize;
        auto check = [&](const torch::Tensor &tensor, const char *field) {
            if (!tensor.defined() || tensor.dim() != 4 || tensor.size(1) != 1 || tensor.size(2) != S ||
                tensor.size(3) != S || tensor.size(0) < 1)
                throw InputError("network input", field,
                                 "expected [B, 1, " + std::to_string(S) + ", " + std::to_string(S) + "], got " +
                                     (tensor.defined() ? shapeText(tensor) : std::string("undefined")));
            if (!tensor.is_floating_point())
                throw InputError("network input", field, "expected a floating-point tensor");
        };
        check(occupancy, "occupancy");
        check(goal, "goal");
        if (occupancy.size(0) != goal.size(0))
            throw InputError("network input", "goal", "batch " + std::to_string(goal.size(0)) +
                                                          " differs from the occupancy batch " +
                                                          std::to_string(occupancy.size(0)));
    }

    PlanningNetwork makeNetwork(const NetworkConfig &config)
    {
        config.validate();
        switch (config.arch)
        {
            case NetworkConfig::Arch::VIN:
                return PlanningNetwork(std::shared_ptr<PlanningNetworkImpl>(std::make_shared<VinImpl>(config)));
            case NetworkConfig::Arch::HVIN:
                return PlanningNetwork(std::shared_ptr<PlanningNetworkImpl>(std::make_shared<HvinImpl>(config)));
            case NetworkConfig::Arch::AVIN2D:
                return PlanningNetwork(std::shared_ptr<PlanningNetworkImpl>(std::make_shared<Avin2dImpl>(config)));
            case NetworkConfig::Arch::AVINSE2:
                return PlanningNetwork(std::shared_ptr<PlanningNetworkImpl>(std::make_shared<AvinSe2Impl>(config)));
        }
        throw InputError("network config", "arch", "unknown architecture");
    }

    torch::Tensor centreNeighbourhood(const torch::Tensor &values, std::int64_t channel)
    {
        const std::int64_t row = values.size(2) / 2;
        const std::int64_t col = values.size(3) / 2;
        return values.select(1, channel).narrow(1, row - 1, 3).narrow(2, col - 1, 3).reshape({values.size(0), 9});
    }

    namespace
    {
        /// Inputs of the VIN / HVIN reactive policy (NetworkConfig::PolicyInput).
        std::int64_t policyWidth(const NetworkConfig &config)
        {
            return config.policyInput == NetworkConfig::PolicyInput::StartQ ? config.qChannels : 9;
        }

        /// StartQ: one more Bellman update, read at the start cell (the window's centre) only;
        /// NeighbourValues: the values of the start's 3 x 3 neighbourhood.
        torch::Tensor baselinePolicyInput(const NetworkConfig &config, const torch::Tensor &value, const torch::Tensor &qr,
                                          const torch::Tensor &transition)
        {
            if (config.policyInput == NetworkConfig::PolicyInput::NeighbourValues)
                return centreNeighbourhood(value);
            const std::int64_t row = value.size(2) / 2, col = value.size(3) / 2;
            // Q(start, a) = qr(start, a) + sum over the 3 x 3 taps of transition(a) * V: a 1 x 1
            // output of the conv on the start's neighbourhood, no full-map update needed.
            auto patch = value.narrow(2, row - 1, 3).narrow(3, col - 1, 3);
            return qr.select(3, col).select(2, row) + torch::conv2d(patch, transition).flatten(1);
        }
    }  // namespace

    // --------------------------------------------------------------------------------- VIN --
    VinImpl::VinImpl(const NetworkConfig &config) : PlanningNetworkImpl(config, NetworkConfig::Arch::VIN)
    {
        const int A = config_.qChannels;
        hidden_ = register_module("hidden", conv(2, config_.features, 3, true));
        reward_ = register_module("reward", conv(config_.features, 1, 1, false));
        qReward_ = register_parameter("q_reward", defaultInitKernel(A, 1));
        transition_ = register_parameter("transition", torch::zeros({A, 1, 3, 3}));
        policy_ = register_module("policy", torch::nn::Linear(torch::nn::LinearOptions(policyWidth(config_), config_.numActions).bias(false)));
    }

    NetworkOutput VinImpl::run(const torch::Tensor &occupancy, const torch::Tensor &goal, ForwardTrace *trace)
    {
        checkInputs(occupancy, goal);
        auto input = torch::cat({occupancy, goal}, 1);
        auto reward = composedConv(input, hidden_, reward_->weight, {});
        // The reward half of every Bellman update, once: Q_k = qr + conv(V_{k-1}, transition).
        auto qr = valueConv(reward, qReward_, 1);
        const std::int64_t A = config_.qChannels;
        auto value = maxOverActions(qr, 1, A);
        for (int k = 1; k < config_.K; ++k)
            value = maxOverActions(qr + valueConv(value, transition_, 1), 1, A);
        auto policyInput = baselinePolicyInput(config_, value, qr, transition_);
        NetworkOutput output{policy_(policyInput), value};
        if (trace)
        {
            trace->stages["reward.hidden"] = hidden_(input);
            trace->stages["reward"] = reward;
            trace->stages["value"] = value;
            trace->stages["policy.input"] = policyInput;
        }
        return output;
    }

    // -------------------------------------------------------------------------------- HVIN --
    HvinImpl::HvinImpl(const NetworkConfig &config) : PlanningNetworkImpl(config, NetworkConfig::Arch::HVIN)
    {
        const int A = config_.qChannels;
        for (int l = 1; l <= config_.levels; ++l)
        {
            const std::string n = std::to_string(l);
            hidden_.push_back(register_module("hidden" + n, conv(2, config_.features, 3, true)));
            reward_.push_back(register_module("reward" + n, conv(config_.features, 1, 1, false)));
            qReward_.push_back(register_parameter("q_reward" + n, defaultInitKernel(A, 1)));
            transition_.push_back(register_parameter("transition" + n, torch::zeros({A, 1, 3, 3})));
        }
        policy_ = register_module("policy", torch::nn::Linear(torch::nn::LinearOptions(policyWidth(config_), config_.numActions).bias(false)));
    }

    NetworkOutput HvinImpl::run(const torch::Tensor &occupancy, const torch::Tensor &goal, ForwardTrace *trace)
    {
        checkInputs(occupancy, goal);
        const int L = config_.levels;
        const std::int64_t A = config_.qChannels;
        // Down-sampled copies of the input (average pooling, as the authors).
        std::vector<torch::Tensor> inputs{torch::cat({occupancy, goal}, 1)};
        for (int l = 1; l < L; ++l)
            inputs.push_back(torch::avg_pool2d(inputs.back(), 2));

        torch::Tensor value, qr;
        for (int l = L - 1; l >= 0; --l)
        {
            const std::string n = std::to_string(l + 1);
            auto reward = composedConv(inputs[l], hidden_[l], reward_[l]->weight, {});
            qr = valueConv(reward, qReward_[l], 1);
            int updates = config_.refineIterations;
            if (l == L - 1)
            {
                value = maxOverActions(qr, 1, A);  // first update from V = 0
                updates = config_.K - 1;
            }
            else
            {
                value = F::interpolate(value, F::InterpolateFuncOptions()
                                                  .size(std::vector<std::int64_t>{inputs[l].size(2), inputs[l].size(3)})
                                                  .mode(torch::kNearest));
            }
            for (int k = 0; k < updates; ++k)
                value = maxOverActions(qr + valueConv(value, transition_[l], 1), 1, A);
            if (trace)
            {
                trace->stages["input" + n] = inputs[l];
                trace->stages["reward.hidden" + n] = hidden_[l](inputs[l]);
                trace->stages["reward" + n] = reward;
                trace->stages["value" + n] = value;
            }
        }
        auto policyInput = baselinePolicyInput(config_, value, qr, transition_[0]);  // qr: level 1's
        if (trace)
            trace->stages["policy.input"] = policyInput;
        return {policy_(policyInput), value};
    }

    // ------------------------------------------------------------------------ LevelPadding --
    LevelPadding::LevelPadding(int levelSize, int levels) : s_(levelSize), levels_(levels), m_(levelSize / 4)
    {
        if (s_ < 4 || s_ % 4 != 0 || levels_ < 1)
            throw InputError("network config", "map_size",
                             "AVIN level maps need a side that is a multiple of 4, got " + std::to_string(s_));
        const std::int64_t s = s_, P = s_ + 2, cells = s * s;
        // Where ring cell (p, q) of a padded level-l map reads in level l+1 (row-major index).
        auto coarseIndex = [&](std::int64_t p, std::int64_t q) {
            return (m_ + floorDiv2(p - 1)) * s + (m_ + floorDiv2(q - 1));
        };
        auto interior = [&](std::int64_t p, std::int64_t q) { return p >= 1 && p <= s && q >= 1 && q <= s; };

        std::vector<std::int64_t> ring(static_cast<std::size_t>(P * P));
        for (std::int64_t p = 0; p < P; ++p)
            for (std::int64_t q = 0; q < P; ++q)
                ring[static_cast<std::size_t>(p * P + q)] = interior(p, q) ? cells : coarseIndex(p, q);
        ringIndex_ = torch::tensor(ring, torch::kLong);

        const std::int64_t zeroSlot = levels_ * cells;
        std::vector<std::int64_t> value(static_cast<std::size_t>(levels_ * P * P));
        for (std::int64_t l = 0; l < levels_; ++l)
            for (std::int64_t p = 0; p < P; ++p)
                for (std::int64_t q = 0; q < P; ++q)
                {
                    std::int64_t source = zeroSlot;
                    if (interior(p, q))
                        source = l * cells + (p - 1) * s + (q - 1);
                    else if (l + 1 < levels_)
                        source = (l + 1) * cells + coarseIndex(p, q);
                    value[static_cast<std::size_t>((l * P + p) * P + q)] = source;
                }
        valueIndex_ = torch::tensor(value, torch::kLong);

        blockMask_ = torch::zeros({s, s}, torch::kBool);
        blockMask_.narrow(0, m_, s - 2 * m_).narrow(1, m_, s - 2 * m_).fill_(true);
    }

    std::vector<torch::Tensor> LevelPadding::padRewards(const std::vector<torch::Tensor> &rewards) const
    {
        const std::int64_t s = s_, P = s_ + 2;
        std::vector<torch::Tensor> padded;
        padded.reserve(rewards.size());
        for (std::size_t l = 0; l < rewards.size(); ++l)
        {
            auto framed = torch::constant_pad_nd(rewards[l], {1, 1, 1, 1});
            if (l + 1 == rewards.size())
            {
                padded.push_back(framed);  // the top level: nothing outside
                continue;
            }
            const auto &coarse = rewards[l + 1];
            const std::int64_t B = coarse.size(0);
            // Mean over the coarse level's features, plus a zero slot for the interior cells.
            auto mean = torch::constant_pad_nd(coarse.mean(1).reshape({B, s * s}), {0, 1});
            auto ringValues = mean.index_select(1, ringIndex_.to(mean.device())).view({B, 1, P, P});
            padded.push_back(framed + ringValues);
        }
        return padded;
    }

    torch::Tensor LevelPadding::exchangeValues(const torch::Tensor &values) const
    {
        std::vector<torch::Tensor> levels{values.narrow(1, 0, 1)};
        const auto mask = blockMask_.to(values.device());
        for (int l = 1; l < levels_; ++l)
        {
            auto pooled = torch::max_pool2d(levels.back(), 2);
            levels.push_back(torch::where(mask, torch::constant_pad_nd(pooled, {m_, m_, m_, m_}), values.narrow(1, l, 1)));
        }
        return torch::cat(levels, 1);
    }

    torch::Tensor LevelPadding::gatherPadded(const std::vector<torch::Tensor> &levelValues, std::int64_t batch) const
    {
        const std::int64_t P = s_ + 2;
        std::vector<torch::Tensor> flat;
        flat.reserve(levelValues.size() + 1);
        for (const auto &v : levelValues)
            flat.push_back(v.reshape({batch, -1}));
        flat.push_back(torch::zeros({batch, 1}, levelValues.front().options()));
        auto all = torch::cat(flat, 1);
        return all.index_select(1, valueIndex_.to(all.device())).view({batch, levels_, P, P});
    }

    torch::Tensor LevelPadding::padValues(const torch::Tensor &values) const
    {
        return gatherPadded({values}, values.size(0));
    }

    torch::Tensor LevelPadding::exchangeAndPad(const torch::Tensor &values) const
    {
        // As exchangeValues, but the per-level maps go straight into the gather (no cat).
        std::vector<torch::Tensor> levels{values.narrow(1, 0, 1)};
        const auto mask = blockMask_.to(values.device());
        for (int l = 1; l < levels_; ++l)
        {
            auto pooled = torch::max_pool2d(levels.back(), 2);
            levels.push_back(torch::where(mask, torch::constant_pad_nd(pooled, {m_, m_, m_, m_}), values.narrow(1, l, 1)));
        }
        return gatherPadded(levels, values.size(0));
    }

    // ----------------------------------------------------------------------------- AVIN-2D --
    Avin2dImpl::Avin2dImpl(const NetworkConfig &config)
      : PlanningNetworkImpl(config, NetworkConfig::Arch::AVIN2D), padding_(config.levelSize(), config.levels)
    {
        const int L = config_.levels, W = config_.features, A = config_.qChannels;
        for (int l = 1; l <= L; ++l)
        {
            const std::string n = std::to_string(l);
            const int features = config_.levelFeatures[static_cast<std::size_t>(l - 1)];
            if (l >= 2)
                abstraction_.push_back(register_module("abstraction" + n, conv(mapChannels(l - 1), mapChannels(l), 3, true)));
            hidden_.push_back(register_module("hidden" + n, conv(mapChannels(l) + 1, W, 3, true)));
            if (l >= 2)
                fuse_.push_back(register_module("fuse" + n, conv(2 * W, W, 1, true)));
            reward_.push_back(register_module("reward" + n, conv(W, features, 1, false)));
            if (l < L)
                down_.push_back(register_module("down" + n, conv(W, W, 3, true)));
            qReward_.push_back(register_parameter("q_reward" + n, defaultInitKernel(A, features)));
        }
        transition_ = register_parameter("transition", torch::zeros({config_.sharedTransition ? A : L * A, 1, 3, 3}));
        policy_ = register_module("policy", torch::nn::Linear(torch::nn::LinearOptions(9, config_.numActions).bias(false)));
    }

    int Avin2dImpl::mapChannels(int level) const
    {
        return level == 1 ? 1 : config_.levelFeatures[static_cast<std::size_t>(level - 1)];
    }

    NetworkOutput Avin2dImpl::run(const torch::Tensor &occupancy, const torch::Tensor &goal, ForwardTrace *trace)
    {
        checkInputs(occupancy, goal);
        const int L = config_.levels;
        const std::int64_t s = padding_.levelSize(), m = s / 4, A = config_.qChannels;
        auto record = [&](const std::string &stage, const torch::Tensor &tensor) {
            if (trace)
                trace->stages[stage] = tensor;
        };

        // Channels-last for training batches: oneDNN's 150-channel convolutions run ~10 % faster
        // in NHWC here; at batch 1 (rollouts) the layout changes cost more than they save.
        const bool channelsLast = occupancy.size(0) >= 16;
        auto layout = [&](const torch::Tensor &tensor) {
            return channelsLast ? tensor.contiguous(at::MemoryFormat::ChannelsLast) : tensor;
        };

        // Abstraction and reward modules, level by level.
        std::vector<torch::Tensor> rewards;
        torch::Tensor map = occupancy, goalMap = goal, pooled;
        for (int l = 1; l <= L; ++l)
        {
            const std::string n = std::to_string(l);
            const auto i = static_cast<std::size_t>(l - 1);
            if (l >= 2)
            {
                map = torch::max_pool2d(abstraction_[i - 1](map), 2);
                goalMap = torch::max_pool2d(goalMap, 2);
            }
            auto levelMap = centreCrop(map, s);
            auto levelGoal = centreCrop(goalMap, s);
            auto input = layout(torch::cat({levelMap, levelGoal}, 1));
            torch::Tensor hidden;
            if (l == 1)
                hidden = hidden_[i](input);
            else
            {
                // H_l = fuse([H'_l, D_{l-1}]) = W_a H'_l + W_b D_{l-1} + b, evaluated without
                // the 300-channel stack: W_a composes with H'_l's conv (exact, both linear), and
                // D_{l-1} is zero outside the block, so W_b runs on the pooled s/2 x s/2 map only.
                const auto &fuse = fuse_[i - 1];
                const std::int64_t W = config_.features;
                hidden = composedConv(input, hidden_[i], fuse->weight.narrow(1, 0, W), fuse->bias) +
                         torch::constant_pad_nd(torch::conv2d(pooled, fuse->weight.narrow(1, W, W)), {m, m, m, m});
                if (trace)
                    record("reward.hidden_own" + n, hidden_[i](input));
            }
            rewards.push_back(reward_[i](hidden));
            if (l < L)
            {
                // Level-l features in level l+1's grid (zero-padded into [m, s-m)): same cell
                // index = same place.
                pooled = torch::max_pool2d(down_[i](layout(hidden)), 2);
                if (trace)
                    record("reward.abstracted" + n, torch::constant_pad_nd(pooled, {m, m, m, m}));
            }
            record("abstraction.map" + n, map);
            record("abstraction.occ" + n, levelMap);
            record("abstraction.goal" + n, levelGoal);
            record("reward.hidden" + n, hidden);
            record("reward" + n, rewards.back());
        }

        // VI module. The reward half of each level's Bellman update, once per forward.
        auto paddedRewards = padding_.padRewards(rewards);
        std::vector<torch::Tensor> qrLevels;
        for (int l = 0; l < L; ++l)
        {
            const auto i = static_cast<std::size_t>(l);
            qrLevels.push_back(valueConv(paddedRewards[i], qReward_[i], 0));
            record("reward.padded" + std::to_string(l + 1), paddedRewards[i]);
        }
        auto qr = torch::cat(qrLevels, 1);  // [B, L A, s, s]
        auto value = maxOverActions(qr, L, A);
        // One convolution updates all levels: a block-diagonal kernel [L A, L, 3, 3] whose block
        // l reads only level l's padded values (cheaper on CPU than a grouped oneDNN conv).
        auto levelEye = torch::eye(L, transition_.options()).view({L, 1, L, 1, 1});
        auto perLevel = transition_.view({config_.sharedTransition ? 1 : L, A, 1, 3, 3});
        auto transition = (perLevel * levelEye).view({L * A, L, 3, 3});
        for (int k = 1; k < config_.K; ++k)
        {
            auto paddedValues = padding_.exchangeAndPad(value);
            value = maxOverActions(qr + valueConv(paddedValues, transition, 0), L, A);
            if (k + 1 == config_.K)
                record("value.padded", paddedValues);
        }
        for (int l = 0; l < L; ++l)
            record("value" + std::to_string(l + 1), value.narrow(1, l, 1));

        auto policyInput = centreNeighbourhood(value, 0);
        record("policy.input", policyInput);
        return {policy_(policyInput), value};
    }
}  // namespace avin::learning
