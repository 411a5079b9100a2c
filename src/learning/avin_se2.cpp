// AVIN-SE2. Speed notes (CPU, batch 128, 2 threads): the authors' code runs its 3D VI as many
// tiny Conv3d calls (per level, per iteration, with padding copies in between) and reaches ~100
// samples/s. Here
// - the orientation axis is folded into the batch: one image per (sample, level, orientation)
//   with the orientation-rolled channels [o-1, o, o+1], so the 3D Bellman conv of all levels is a
//   single 2D conv (3 -> A channels, native im2col path) per iteration;
// - the inter-level exchange + cyclic padding is one gather over an index built at construction
//   (plus a max-pool3d and a where per level for fine -> coarse);
// - the reward half of every Bellman update is computed once per forward;
// - the footprint transform is a fixed depthwise convolution.
#include "avin_se2.h"

#include <algorithm>
#include <cmath>

#include "avin/grid/error.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

namespace avin::learning
{
    namespace
    {
        torch::nn::Conv2d conv(int in, int out, int kernel, bool bias)
        {
            return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).padding(kernel / 2).bias(bias));
        }

        torch::Tensor indexTensor(const std::vector<std::int64_t> &index)
        {
            return torch::tensor(index, torch::kLong);
        }

        /// The Bellman convolution of rolled maps [images, 3 C, s+2, s+2] (pad 0). Unlike the 2D
        /// networks' 1-channel value maps (detail::valueConv), these have 3+ channels and
        /// thousands of images per batch: oneDNN is ~2x faster than the native im2col path here
        /// (measured at batch 128, S = 32, 1 thread: 15 vs 33 ms forward + backward per update; at
        /// batch 1 it is no slower either).
        torch::Tensor rolledConv(const torch::Tensor &rolled, const torch::Tensor &weight)
        {
            return torch::conv2d(rolled, weight);
        }
    }  // namespace

    grid::Footprint networkFootprint(const NetworkConfig &config)
    {
        if (config.footprint == "centauro")
            return grid::Footprint::centauro();
        throw InputError("network config", "footprint", "unknown footprint '" + config.footprint + "' (built in: centauro)");
    }

    std::vector<std::vector<grid::CellOffset>> levelFootprintCells(const grid::Footprint &footprint, double resolution,
                                                                   int numHeadings, int orientations, int scale)
    {
        if (orientations < 1 || numHeadings < orientations || numHeadings % orientations != 0 || scale < 1)
            throw InputError("network config", "orientations",
                             std::to_string(numHeadings) + " headings do not split into " + std::to_string(orientations) +
                                 " orientations");
        const int f = numHeadings / orientations;
        std::vector<std::vector<grid::CellOffset>> cells(static_cast<std::size_t>(orientations));
        for (int o = 0; o < orientations; ++o)
        {
            // At f = 1 this is exactly SE2LatticeGeometry::headingAngle(o) (same expression).
            const double theta = (f * o + (f - 1) / 2.0) * 2.0 * M_PI / numHeadings;
            cells[static_cast<std::size_t>(o)] = footprint.coveredCells(0.5, 0.5, theta, resolution * scale);
        }
        return cells;
    }

    // ------------------------------------------------------------------ OrientedLevelPadding --
    OrientedLevelPadding::OrientedLevelPadding(int levelSize, std::vector<int> orientations)
      : s_(levelSize), m_(levelSize / 4), orientations_(std::move(orientations))
    {
        const int L = levels();
        if (s_ < 4 || s_ % 4 != 0 || L < 1)
            throw InputError("network config", "map_size",
                             "AVIN level maps need a side that is a multiple of 4, got " + std::to_string(s_));
        for (int l = 0; l < L; ++l)
        {
            const int O = orientations_[static_cast<std::size_t>(l)];
            if (O < 1 || (l + 1 < L && O != 2 * orientations_[static_cast<std::size_t>(l + 1)]))
                throw InputError("network config", "orientations",
                                 "each level needs half the orientations of the previous one");
        }
        const std::int64_t s = s_, P = s_ + 2, cells = s * s;
        auto coarseIndex = [&](std::int64_t p, std::int64_t q) {
            return (m_ + detail::floorDiv2(p - 1)) * s + (m_ + detail::floorDiv2(q - 1));
        };
        auto interior = [&](std::int64_t p, std::int64_t q) { return p >= 1 && p <= s && q >= 1 && q <= s; };

        std::int64_t offset = 0;
        for (int l = 0; l < L; ++l)
        {
            valueOffset_.push_back(offset);
            offset += orientations_[static_cast<std::size_t>(l)] * cells;
            totalOrientations_ += orientations_[static_cast<std::size_t>(l)];
        }
        const std::int64_t zeroSlot = offset;

        // Values: [image (l, o)][d][p][q] <- [values | 0].
        std::vector<std::int64_t> value;
        value.reserve(static_cast<std::size_t>(totalOrientations_ * 3 * P * P));
        for (int l = 0; l < L; ++l)
        {
            const std::int64_t O = orientations_[static_cast<std::size_t>(l)];
            for (std::int64_t o = 0; o < O; ++o)
                for (std::int64_t d = 0; d < 3; ++d)
                {
                    const std::int64_t oo = (o + d - 1 + O) % O;  // cyclic orientation
                    for (std::int64_t p = 0; p < P; ++p)
                        for (std::int64_t q = 0; q < P; ++q)
                        {
                            std::int64_t source = zeroSlot;
                            if (interior(p, q))
                                source = valueOffset_[static_cast<std::size_t>(l)] + oo * cells + (p - 1) * s + (q - 1);
                            else if (l + 1 < L)
                                source = valueOffset_[static_cast<std::size_t>(l + 1)] + (oo / 2) * cells + coarseIndex(p, q);
                            value.push_back(source);
                        }
                }
        }
        valueIndex_ = indexTensor(value);

        // Rewards of level l: [o][d][f][p][q] <- [R_l (f, o, i, j) | mean_{l+1} (o, i, j) | 0]. The
        // index holds the (o, d, p, q) part for feature 0; rollRewards expands it over the features
        // (whose count it only learns from the tensors).
        for (int l = 0; l < L; ++l)
        {
            const std::int64_t O = orientations_[static_cast<std::size_t>(l)];
            const bool hasCoarse = l + 1 < L;
            std::vector<std::int64_t> index;
            index.reserve(static_cast<std::size_t>(O * 3 * P * P));
            for (std::int64_t o = 0; o < O; ++o)
                for (std::int64_t d = 0; d < 3; ++d)
                {
                    const std::int64_t oo = (o + d - 1 + O) % O;
                    for (std::int64_t p = 0; p < P; ++p)
                        for (std::int64_t q = 0; q < P; ++q)
                        {
                            // Encoded: >= 0 a cell of R_l at feature 0 (oo, i, j); -1 - k the k-th
                            // entry of [mean_{l+1} | 0].
                            std::int64_t source;
                            if (interior(p, q))
                                source = oo * cells + (p - 1) * s + (q - 1);
                            else if (hasCoarse)
                                source = -1 - ((oo / 2) * cells + coarseIndex(p, q));
                            else
                                source = -1 - 0;  // the zero slot (no coarse part at the top)
                            index.push_back(source);
                        }
                }
            rewardIndex_.push_back(indexTensor(index));
        }

        blockMask_ = torch::zeros({s, s}, torch::kBool);
        blockMask_.narrow(0, m_, s - 2 * m_).narrow(1, m_, s - 2 * m_).fill_(true);
    }

    std::vector<torch::Tensor> OrientedLevelPadding::rollRewards(const std::vector<torch::Tensor> &rewards) const
    {
        const int L = levels();
        if (static_cast<int>(rewards.size()) != L)
            throw InputError("network", "rewards", "expected one reward map per level");
        const std::int64_t s = s_, P = s_ + 2, cells = s * s;
        std::vector<torch::Tensor> rolled;
        rolled.reserve(rewards.size());
        for (int l = 0; l < L; ++l)
        {
            const auto &r = rewards[static_cast<std::size_t>(l)];  // [B, F, O, s, s]
            const std::int64_t B = r.size(0), F = r.size(1), O = orientations_[static_cast<std::size_t>(l)];
            const std::int64_t own = F * O * cells;
            std::vector<torch::Tensor> parts;
            parts.reserve(3);
            parts.push_back(r.reshape({B, own}));
            if (l + 1 < L)
                parts.push_back(rewards[static_cast<std::size_t>(l + 1)].mean(1).reshape({B, -1}));  // [B, O_{l+1} s^2]
            parts.push_back(torch::zeros({B, 1}, r.options()));
            auto source = torch::cat(parts, 1);
            // Expand the (o, d, p, q) index over the features: [o][d][f][p][q].
            auto base = rewardIndex_[static_cast<std::size_t>(l)].to(r.device()).view({O, 3, 1, P * P});
            auto feature = torch::arange(F, base.options()).view({1, 1, F, 1}) * (O * cells);
            auto index = torch::where(base >= 0, base + feature, own - 1 - base).reshape({-1});
            rolled.push_back(source.index_select(1, index).view({B * O, 3 * F, P, P}));
        }
        return rolled;
    }

    std::vector<torch::Tensor> OrientedLevelPadding::exchangedLevels(const torch::Tensor &values) const
    {
        const int L = levels();
        const std::int64_t B = values.size(0), s = s_, m = m_;
        const auto mask = blockMask_.to(values.device());
        std::vector<torch::Tensor> levels;
        levels.reserve(static_cast<std::size_t>(L));
        for (int l = 0; l < L; ++l)
        {
            const std::int64_t O = orientations_[static_cast<std::size_t>(l)];
            auto own = values.narrow(1, valueOffset_[static_cast<std::size_t>(l)], O * s * s).view({B, O, s, s});
            if (l == 0)
            {
                levels.push_back(own);
                continue;
            }
            // Max over the orientation pair {2o, 2o+1} and the 2x2 cells of the (updated) finer level.
            auto pooled = torch::max_pool3d(levels.back().unsqueeze(1), {2, 2, 2}).squeeze(1);  // [B, O, s/2, s/2]
            levels.push_back(torch::where(mask, torch::constant_pad_nd(pooled, {m, m, m, m}), own));
        }
        return levels;
    }

    torch::Tensor OrientedLevelPadding::exchangeValues(const torch::Tensor &values) const
    {
        const std::int64_t B = values.size(0);
        std::vector<torch::Tensor> flat;
        for (const auto &v : exchangedLevels(values))
            flat.push_back(v.reshape({B, -1}));
        return torch::cat(flat, 1);
    }

    torch::Tensor OrientedLevelPadding::rollValues(const torch::Tensor &values) const
    {
        const std::int64_t B = values.size(0), P = s_ + 2;
        auto all = torch::cat({values, torch::zeros({B, 1}, values.options())}, 1);
        return all.index_select(1, valueIndex_.to(all.device())).view({B * totalOrientations_, 3, P, P});
    }

    torch::Tensor OrientedLevelPadding::exchangeAndRoll(const torch::Tensor &values) const
    {
        const std::int64_t B = values.size(0), P = s_ + 2;
        std::vector<torch::Tensor> flat;
        for (const auto &v : exchangedLevels(values))
            flat.push_back(v.reshape({B, -1}));
        flat.push_back(torch::zeros({B, 1}, values.options()));
        auto all = torch::cat(flat, 1);
        return all.index_select(1, valueIndex_.to(all.device())).view({B * totalOrientations_, 3, P, P});
    }

    // --------------------------------------------------------------------------- AVIN-SE2 --
    namespace
    {
        std::vector<int> orientationList(const NetworkConfig &config)
        {
            config.validate();
            std::vector<int> list;
            for (int l = 1; l <= config.levels; ++l)
                list.push_back(config.levelOrientations(l));
            return list;
        }
    }  // namespace

    std::vector<std::pair<int, int>> AvinSe2Impl::hiddenLayers(int level, int features)
    {
        // The authors' widths (reference/authors-code.md 3.2): Level-1 10 (5x5), 30, 60; Level-2
        // 90 (5x5), 120; Level-3 150 (= features).
        if (level == 1)
            return {{10, 5}, {30, 3}, {60, 3}};
        if (level == 2)
            return {{90, 5}, {120, 3}};
        return {{features, 3}};
    }

    AvinSe2Impl::AvinSe2Impl(const NetworkConfig &config)
      : PlanningNetworkImpl(config, NetworkConfig::Arch::AVINSE2), padding_(config.levelSize(), orientationList(config))
    {
        const int L = config_.levels, A = config_.qChannels;
        const grid::Footprint footprint = networkFootprint(config_);
        int previousWidth = 0;
        for (int l = 1; l <= L; ++l)
        {
            const std::string n = std::to_string(l);
            const int F = config_.levelFeatures[static_cast<std::size_t>(l - 1)];
            const int O = config_.levelOrientations(l);
            if (l >= 2)
                abstraction_.push_back(register_module("abstraction" + n, conv(mapChannels(l - 1), mapChannels(l), 3, true)));
            std::vector<torch::nn::Conv2d> chain;
            int in = mapChannels(l) + 1;
            int k = 0;
            for (const auto &[width, kernel] : hiddenLayers(l, config_.features))
            {
                chain.push_back(register_module("hidden" + n + "_" + std::to_string(k++), conv(in, width, kernel, true)));
                in = width;
            }
            hidden_.push_back(std::move(chain));
            const int width = in;
            if (l >= 2)
                fuse_.push_back(register_module("fuse" + n, conv(width + previousWidth, width, 1, true)));
            reward_.push_back(register_module("reward" + n, conv(width, F * O, 1, false)));
            if (l < L)
                down_.push_back(register_module("down" + n, conv(width, width, 3, true)));
            {
                torch::Tensor weight = torch::empty({A, F, 3, 3, 3});
                torch::nn::init::kaiming_uniform_(weight, std::sqrt(5.0));
                qReward_.push_back(register_parameter("q_reward" + n, weight));
            }
            previousWidth = width;

            // The fixed footprint kernel of this level.
            auto cells = levelFootprintCells(footprint, config_.resolution, config_.numOrientations, O, 1 << (l - 1));
            int radius = 0;
            for (const auto &list : cells)
                for (const auto &c : list)
                    radius = std::max({radius, std::abs(c.dx), std::abs(c.dy)});
            const int side = 2 * radius + 1;
            auto kernel = torch::zeros({O, side, side});
            auto acc = kernel.accessor<float, 3>();
            for (int o = 0; o < O; ++o)
                for (const auto &c : cells[static_cast<std::size_t>(o)])
                    acc[o][c.dy + radius][c.dx + radius] = 1.0f;  // row = y, col = x; each cell once
            footprintKernel_.push_back(kernel.unsqueeze(0).expand({F, O, side, side}).reshape({F * O, 1, side, side}).contiguous());
            footprintRadius_.push_back(radius);
            footprintCells_.push_back(std::move(cells));
            // Context: as much of the footprint's reach around the block as the level's map has.
            const int levelMapSide = config_.mapSize >> (l - 1), s = config_.levelSize();
            contextMargin_.push_back(config_.footprintContext ? std::min(radius, (levelMapSide - s) / 2) : 0);
        }
        transition_ = register_parameter("transition", torch::zeros({config_.sharedTransition ? A : L * A, 1, 3, 3, 3}));
        policy_ = register_module("policy", torch::nn::Linear(torch::nn::LinearOptions(10, config_.numActions).bias(false)));

        // The start's 10 neighbour states in Level-1's flat [O_1, s, s] values, per start heading.
        const std::int64_t s = config_.levelSize(), c = s / 2, O1 = config_.numOrientations;
        std::vector<std::int64_t> neighbours;
        for (std::int64_t h = 0; h < O1; ++h)
        {
            for (int a = 0; a < search::NUM_MOVES_2D; ++a)
                neighbours.push_back(h * s * s + (c + search::MOVE_DY[static_cast<std::size_t>(a)]) * s +
                                     (c + search::MOVE_DX[static_cast<std::size_t>(a)]));
            neighbours.push_back(((h - 1 + O1) % O1) * s * s + c * s + c);  // ACTION_TURN_RIGHT (8)
            neighbours.push_back(((h + 1) % O1) * s * s + c * s + c);       // ACTION_TURN_LEFT (9)
        }
        static_assert(search::ACTION_TURN_RIGHT == 8 && search::ACTION_TURN_LEFT == 9, "lattice action order");
        neighbourIndex_ = torch::tensor(neighbours, torch::kLong).view({O1, 10});
    }

    int AvinSe2Impl::mapChannels(int level) const
    {
        return level == 1 ? 1 : config_.levelFeatures[static_cast<std::size_t>(level - 1)];
    }

    torch::Tensor AvinSe2Impl::footprintTransform(int level, const torch::Tensor &rawReward, std::int64_t margin) const
    {
        const auto i = static_cast<std::size_t>(level - 1);
        const auto &kernel = footprintKernel_.at(i);
        if (margin < 0 || margin > footprintRadius_[i] || 2 * margin >= rawReward.size(2) || 2 * margin >= rawReward.size(3))
            throw InputError("network", "footprint margin",
                             std::to_string(margin) + " does not fit Level-" + std::to_string(level) + "'s reach " +
                                 std::to_string(footprintRadius_[i]) + " and map " + detail::shapeText(rawReward));
        const std::int64_t pad = footprintRadius_[i] - margin;
        return torch::conv2d(rawReward, kernel.to(rawReward.device(), rawReward.scalar_type()), {}, 1,
                             torch::IntArrayRef{pad, pad}, 1, kernel.size(0));
    }

    NetworkOutput AvinSe2Impl::run(const torch::Tensor &, const torch::Tensor &, ForwardTrace *)
    {
        throw InputError("network input", "heading", "AVINSE2 needs the start heading per sample");
    }

    NetworkOutput AvinSe2Impl::run(const torch::Tensor &occupancy, const torch::Tensor &goal, const torch::Tensor &headingIn,
                                   ForwardTrace *trace)
    {
        checkInputs(occupancy, goal);
        const std::int64_t B = occupancy.size(0);
        const std::int64_t O1 = config_.numOrientations;
        if (!headingIn.defined() || headingIn.dim() != 1 || headingIn.size(0) != B ||
            headingIn.is_floating_point() || headingIn.is_complex() || headingIn.scalar_type() == torch::kBool)
            throw InputError("network input", "heading",
                             "expected an integer tensor [" + std::to_string(B) + "], got " +
                                 (headingIn.defined() ? detail::shapeText(headingIn) : std::string("undefined")));
        const torch::Tensor heading = headingIn.to(occupancy.device(), torch::kLong);
        {
            const auto range = torch::stack({heading.min(), heading.max()}).to(torch::kCPU);
            const auto lo = range[0].item<std::int64_t>(), hi = range[1].item<std::int64_t>();
            if (lo < 0 || hi >= O1)
                throw InputError("network input", "heading",
                                 "start headings must be in [0, " + std::to_string(O1) + "), got " + std::to_string(lo) +
                                     " .. " + std::to_string(hi));
        }

        const int L = config_.levels;
        const std::int64_t s = config_.levelSize(), m = s / 4, A = config_.qChannels, P = s + 2;
        auto record = [&](const std::string &stage, const torch::Tensor &tensor) {
            if (trace)
                trace->stages[stage] = tensor;
        };

        // Abstraction and reward modules, level by level.
        std::vector<torch::Tensor> rewards;  // [B, F_l, O_l, s, s]
        torch::Tensor map = occupancy, goalMap = goal, pooled;
        for (int l = 1; l <= L; ++l)
        {
            const std::string n = std::to_string(l);
            const auto i = static_cast<std::size_t>(l - 1);
            const std::int64_t F = config_.levelFeatures[i], O = config_.levelOrientations(l);
            if (l >= 2)
            {
                map = torch::max_pool2d(abstraction_[i - 1](map), 2);
                goalMap = torch::max_pool2d(goalMap, 2);
            }
            // The block and its footprint context (r cells on each side; 0 without).
            const std::int64_t r = contextMargin_[i], wide = s + 2 * r;
            auto levelMap = detail::centreCrop(map, wide);
            auto levelGoal = detail::centreCrop(goalMap, wide);
            torch::Tensor hidden = torch::cat({levelMap, levelGoal}, 1);
            for (auto &layer : hidden_[i])
                hidden = layer(hidden);
            if (l >= 2)
            {
                // H_l = fuse([H'_l, D_{l-1}]) = W_a H'_l + b + W_b D_{l-1}; D_{l-1} is zero
                // outside the block [m, s-m), so W_b runs on the pooled s/2 x s/2 map only.
                const auto &fuse = fuse_[i - 1];
                const std::int64_t W = hidden.size(1), Wp = pooled.size(1);
                if (trace)
                    record("reward.hidden_own" + n, hidden);
                const std::int64_t at = m + r;  // the block [m, s-m) of the wide map
                hidden = torch::conv2d(hidden, fuse->weight.narrow(1, 0, W), fuse->bias) +
                         torch::constant_pad_nd(torch::conv2d(pooled, fuse->weight.narrow(1, W, Wp)), {at, at, at, at});
            }
            auto raw = reward_[i](hidden);  // [B, F O, wide, wide], channel f O + o
            auto reward = footprintTransform(l, raw, r);
            rewards.push_back(reward.view({B, F, O, s, s}));
            if (l < L)
            {
                pooled = torch::max_pool2d(down_[i](hidden.narrow(2, r, s).narrow(3, r, s)), 2);  // the block only
                if (trace)
                    record("reward.abstracted" + n, torch::constant_pad_nd(pooled, {m, m, m, m}));
            }
            record("abstraction.map" + n, map);
            record("abstraction.occ" + n, levelMap);
            record("abstraction.goal" + n, levelGoal);
            record("reward.hidden" + n, hidden);
            record("reward.raw" + n, raw);
            record("reward" + n, rewards.back());
        }

        // VI module. The reward half of every level's Bellman update, once per forward.
        auto rolledRewards = padding_.rollRewards(rewards);
        std::vector<torch::Tensor> qrLevels;
        for (int l = 0; l < L; ++l)
        {
            const auto i = static_cast<std::size_t>(l);
            const std::int64_t F = config_.levelFeatures[i], O = config_.levelOrientations(l + 1);
            // [A, F, d, 3, 3] -> [A, d F, 3, 3]: the rolled channel order d * F + f.
            auto kernel = qReward_[i].permute({0, 2, 1, 3, 4}).reshape({A, 3 * F, 3, 3});
            qrLevels.push_back(rolledConv(rolledRewards[i], kernel).view({B, O, A, s, s}));
            record("reward.rolled" + std::to_string(l + 1), rolledRewards[i]);
        }
        const std::int64_t images = padding_.totalOrientations();
        auto qr = torch::cat(qrLevels, 1).view({B * images, A, s, s});
        auto value = detail::maxOverActions(qr, 1, A).reshape({B, -1});  // first update from V = 0

        const bool shared = config_.sharedTransition;
        std::vector<torch::Tensor> transitions;
        if (shared)
            transitions.push_back(transition_.view({A, 3, 3, 3}));
        else
            for (int l = 0; l < L; ++l)
                transitions.push_back(transition_.narrow(0, l * A, A).view({A, 3, 3, 3}));
        for (int k = 1; k < config_.K; ++k)
        {
            auto rolled = padding_.exchangeAndRoll(value);  // [B images, 3, P, P]
            torch::Tensor q;
            if (shared)
                q = qr + rolledConv(rolled, transitions[0]);
            else
            {
                auto perImage = rolled.view({B, images, 3, P, P});
                std::vector<torch::Tensor> parts;
                std::int64_t first = 0;
                for (int l = 0; l < L; ++l)
                {
                    const std::int64_t O = config_.levelOrientations(l + 1);
                    auto levelRolled = perImage.narrow(1, first, O).reshape({B * O, 3, P, P});
                    parts.push_back(rolledConv(levelRolled, transitions[static_cast<std::size_t>(l)]).view({B, O, A, s, s}));
                    first += O;
                }
                q = qr + torch::cat(parts, 1).view({B * images, A, s, s});
            }
            value = detail::maxOverActions(q, 1, A).reshape({B, -1});
            if (k + 1 == config_.K)
                record("value.rolled", rolled);
        }

        NetworkOutput output;
        std::vector<torch::Tensor> bestHeading;
        std::int64_t offset = 0;
        for (int l = 0; l < L; ++l)
        {
            const std::int64_t O = config_.levelOrientations(l + 1);
            auto levelValue = value.narrow(1, offset, O * s * s).view({B, O, s, s});
            offset += O * s * s;
            output.orientedValues.push_back(levelValue);
            bestHeading.push_back(levelValue.amax(1));
            record("value" + std::to_string(l + 1), levelValue);
        }
        output.values = torch::stack(bestHeading, 1);

        auto index = neighbourIndex_.to(value.device()).index_select(0, heading);  // [B, 10]
        auto policyInput = value.narrow(1, 0, O1 * s * s).gather(1, index);
        record("policy.input", policyInput);
        output.logits = policy_(policyInput);
        return output;
    }
}  // namespace avin::learning
