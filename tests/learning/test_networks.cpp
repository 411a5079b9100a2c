// Tests of the planning networks (VIN, HVIN, AVIN-2D) and their config: shapes of every stage,
// the fast evaluation paths against the paper's literal layers, the inter-level padding against
// hand-computed values, gradients, determinism, save/load, a tiny training. Whole file: ~5 s.
#include <gtest/gtest.h>

#include <sstream>

#include "avin/grid/error.h"
#include "avin/learning/network_config.h"
#include "networks.h"

using avin::learning::ForwardTrace;
using avin::learning::LevelPadding;
using avin::learning::makeNetwork;
using avin::learning::NetworkConfig;
using avin::learning::PlanningNetwork;
using Arch = NetworkConfig::Arch;

namespace
{
    const Arch ALL_ARCHS[] = {Arch::VIN, Arch::HVIN, Arch::AVIN2D};

    struct Batch
    {
        torch::Tensor occupancy, goal, labels;
    };

    /// Random obstacle windows (density 0.2), one goal per sample away from the robot, labels =
    /// the move towards the goal (sign of drow, dcol), indexed in a fixed local order.
    Batch randomBatch(std::int64_t batch, std::int64_t S, std::uint64_t seed)
    {
        torch::manual_seed(seed);
        Batch b;
        b.occupancy = (torch::rand({batch, 1, S, S}) < 0.2).to(torch::kFloat);
        b.goal = torch::zeros({batch, 1, S, S});
        b.labels = torch::empty({batch}, torch::kLong);
        auto cells = torch::randint(0, S * S, {batch}, torch::kLong);
        const std::int64_t c = S / 2;
        for (std::int64_t i = 0; i < batch; ++i)
        {
            std::int64_t cell = cells[i].item<std::int64_t>();
            if (cell == c * S + c)
                cell = 0;
            const std::int64_t row = cell / S, col = cell % S;
            b.goal[i][0][row][col] = 1.0f;
            b.occupancy[i][0][row][col] = 0.0f;
            b.occupancy[i][0][c][c] = 0.0f;
            const int dr = (row > c) - (row < c), dc = (col > c) - (col < c);
            int index = (dr + 1) * 3 + (dc + 1);  // 0..8 without the centre 4
            b.labels[i] = index > 4 ? index - 1 : index;
        }
        return b;
    }

    std::vector<std::int64_t> shape(const torch::Tensor &tensor)
    {
        return tensor.sizes().vec();
    }

    using Shape = std::vector<std::int64_t>;

    torch::Tensor matrix(const std::vector<std::vector<float>> &rows)
    {
        const auto h = static_cast<std::int64_t>(rows.size()), w = static_cast<std::int64_t>(rows[0].size());
        auto t = torch::empty({h, w});
        for (std::int64_t i = 0; i < h; ++i)
            for (std::int64_t j = 0; j < w; ++j)
                t[i][j] = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
        return t;
    }

    void expectEqual(const torch::Tensor &actual, const torch::Tensor &expected, const std::string &what)
    {
        ASSERT_EQ(shape(actual), shape(expected)) << what;
        auto a = actual.contiguous(), e = expected.contiguous();
        for (std::int64_t i = 0; i < a.numel(); ++i)
            EXPECT_FLOAT_EQ(a.view(-1)[i].item<float>(), e.view(-1)[i].item<float>())
                << what << " at flat index " << i << " (row " << i / a.size(-1) << ", col " << i % a.size(-1) << ")";
    }
}  // namespace

// ------------------------------------------------------------------------------- config --
TEST(NetworksConfig, PaperDefaults)
{
    auto vin32 = NetworkConfig::defaults(Arch::VIN, 32);
    EXPECT_EQ(vin32.K, 40);
    EXPECT_EQ(vin32.levels, 1);
    EXPECT_EQ(NetworkConfig::defaults(Arch::VIN, 64).K, 80);

    auto hvin32 = NetworkConfig::defaults(Arch::HVIN, 32);
    EXPECT_EQ(hvin32.levels, 3);
    EXPECT_EQ(hvin32.K, 10);  // VIN's K at the coarsest 8 x 8
    EXPECT_EQ(hvin32.refineIterations, 2);
    EXPECT_EQ(NetworkConfig::defaults(Arch::HVIN, 64).K, 20);
    EXPECT_EQ(NetworkConfig::defaults(Arch::HVIN, 128).levels, 4);

    auto avin32 = NetworkConfig::defaults(Arch::AVIN2D, 32);
    EXPECT_EQ(avin32.K, 15);
    EXPECT_EQ(avin32.levels, 3);
    EXPECT_EQ(avin32.levelSize(), 8);
    EXPECT_EQ(avin32.features, 150);
    EXPECT_EQ(avin32.levelFeatures, (std::vector<int>{1, 2, 6}));
    EXPECT_TRUE(avin32.sharedTransition);
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVIN2D, 64).K, 30);
    auto avin128 = NetworkConfig::defaults(Arch::AVIN2D, 128);
    EXPECT_EQ(avin128.levels, 4);
    EXPECT_EQ(avin128.levelSize(), 16);
    EXPECT_EQ(avin128.K, 30);
    EXPECT_EQ(avin128.levelFeatures, (std::vector<int>{1, 2, 6, 10}));
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVIN2D, 128, 3).levelSize(), 32);
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVIN2D, 16).levelSize(), 4);
}

TEST(NetworksConfig, ArchNames)
{
    for (Arch arch : ALL_ARCHS)
        EXPECT_EQ(avin::learning::parseArch(avin::learning::archName(arch)), arch);
    EXPECT_EQ(avin::learning::archName(Arch::AVIN2D), "AVIN2D");
    EXPECT_EQ(avin::learning::parseArch("avin-2d"), Arch::AVIN2D);
    EXPECT_EQ(avin::learning::parseArch("hvin"), Arch::HVIN);
    EXPECT_THROW(avin::learning::parseArch("GPPN"), avin::InputError);
    EXPECT_THROW(avin::learning::parseArch(""), avin::InputError);
}

TEST(NetworksConfig, RejectsInvalidSizes)
{
    EXPECT_THROW(NetworkConfig::defaults(Arch::AVIN2D, 30), avin::InputError);  // not a multiple of 16
    EXPECT_THROW(NetworkConfig::defaults(Arch::AVIN2D, 0), avin::InputError);
    EXPECT_THROW(NetworkConfig::defaults(Arch::AVIN2D, -32), avin::InputError);
    EXPECT_THROW(NetworkConfig::defaults(Arch::AVIN2D, 8), avin::InputError);       // s = 2: m = 0
    EXPECT_THROW(NetworkConfig::defaults(Arch::AVIN2D, 16, 4), avin::InputError);   // needs a multiple of 32
    EXPECT_NO_THROW(NetworkConfig::defaults(Arch::AVIN2D, 32, 4));                  // s = 4
    EXPECT_THROW(NetworkConfig::defaults(Arch::HVIN, 36, 4), avin::InputError);     // 36 / 8
    EXPECT_THROW(NetworkConfig::defaults(Arch::VIN, 2000), avin::InputError);       // above MAX_MAP_SIZE
    EXPECT_THROW(NetworkConfig::defaults(Arch::VIN, 31), avin::InputError);         // odd
    try
    {
        NetworkConfig::defaults(Arch::AVIN2D, 40);
        FAIL() << "no exception";
    }
    catch (const avin::InputError &e)
    {
        EXPECT_NE(std::string(e.what()).find("map_size"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("multiple of 4 * 2^(levels-1) = 16"), std::string::npos) << e.what();
    }

    auto config = NetworkConfig::defaults(Arch::VIN, 32);
    config.levels = 2;
    EXPECT_THROW(config.validate(), avin::InputError);
    config = NetworkConfig::defaults(Arch::AVIN2D, 32);
    config.levelFeatures = {1, 2};
    EXPECT_THROW(config.validate(), avin::InputError);
    config = NetworkConfig::defaults(Arch::AVIN2D, 32);
    config.numActions = 9;
    EXPECT_THROW(config.validate(), avin::InputError);
    config = NetworkConfig::defaults(Arch::AVIN2D, 32);
    config.K = 0;
    EXPECT_THROW(config.validate(), avin::InputError);
    EXPECT_THROW(makeNetwork(config), avin::InputError);
}

TEST(NetworksConfig, DescriptionRoundTrip)
{
    for (Arch arch : ALL_ARCHS)
    {
        auto config = NetworkConfig::defaults(arch, 64);
        config.K += 3;
        config.features = 20;
        if (arch == Arch::AVIN2D)
        {
            config.sharedTransition = false;
            config.levelFeatures = {1, 3, 5};
        }
        if (arch == Arch::HVIN)
            config.refineIterations = 1;
        auto description = config.describe();
        EXPECT_EQ(description.at("arch"), avin::learning::archName(arch));
        auto back = NetworkConfig::fromDescription(description);
        EXPECT_EQ(back, config) << avin::learning::archName(arch);
        EXPECT_EQ(back.describe(), description);
    }
    auto description = NetworkConfig::defaults(Arch::AVIN2D, 32).describe();
    EXPECT_EQ(description.at("level_features"), "1,2,6");
    EXPECT_EQ(description.at("shared_transition"), "true");

    auto bad = description;
    bad["colour"] = "red";
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    bad = description;
    bad["k"] = "15x";
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    bad = description;
    bad["level_features"] = "1,,6";
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    bad = description;
    bad["levels"] = "99999999999";
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    bad = description;
    bad.erase("map_size");
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    // Missing optional keys take the defaults.
    EXPECT_EQ(NetworkConfig::fromDescription({{"arch", "AVIN2D"}, {"map_size", "64"}}),
              NetworkConfig::defaults(Arch::AVIN2D, 64));
}

// ------------------------------------------------------------------------------- shapes --
TEST(NetworksShapes, EveryStageForEveryMapSize)
{
    torch::NoGradGuard noGrad;
    const std::int64_t B = 2;
    for (std::int64_t S : {16, 32, 64, 128})
    {
        auto batch = randomBatch(B, S, 1);
        for (Arch arch : ALL_ARCHS)
        {
            SCOPED_TRACE(avin::learning::archName(arch) + " S=" + std::to_string(S));
            auto config = NetworkConfig::defaults(arch, S);
            torch::manual_seed(0);
            auto net = makeNetwork(config);
            EXPECT_EQ(net->name(), avin::learning::archName(arch));
            ForwardTrace trace = net->trace(batch.occupancy, batch.goal);
            EXPECT_EQ(shape(trace.at("logits")), (Shape{B, 8}));
            EXPECT_EQ(shape(trace.at("policy.input")), (Shape{B, 9}));
            EXPECT_TRUE(torch::isfinite(trace.at("logits")).all().item<bool>());
            const std::int64_t W = config.features;
            if (arch == Arch::VIN)
            {
                EXPECT_EQ(shape(trace.at("reward.hidden")), (Shape{B, W, S, S}));
                EXPECT_EQ(shape(trace.at("reward")), (Shape{B, 1, S, S}));
                EXPECT_EQ(shape(trace.at("value")), (Shape{B, 1, S, S}));
            }
            else if (arch == Arch::HVIN)
            {
                for (int l = 1; l <= config.levels; ++l)
                {
                    const std::string n = std::to_string(l);
                    const std::int64_t side = S >> (l - 1);
                    EXPECT_EQ(shape(trace.at("input" + n)), (Shape{B, 2, side, side}));
                    EXPECT_EQ(shape(trace.at("reward.hidden" + n)), (Shape{B, W, side, side}));
                    EXPECT_EQ(shape(trace.at("reward" + n)), (Shape{B, 1, side, side}));
                    EXPECT_EQ(shape(trace.at("value" + n)), (Shape{B, 1, side, side}));
                }
            }
            else
            {
                const std::int64_t s = config.levelSize(), L = config.levels;
                for (int l = 1; l <= L; ++l)
                {
                    const std::string n = std::to_string(l);
                    const std::int64_t F = config.levelFeatures[static_cast<std::size_t>(l - 1)];
                    const std::int64_t C = l == 1 ? 1 : F;  // abstraction-map channels
                    const std::int64_t side = S >> (l - 1);
                    EXPECT_EQ(shape(trace.at("abstraction.map" + n)), (Shape{B, C, side, side}));
                    EXPECT_EQ(shape(trace.at("abstraction.occ" + n)), (Shape{B, C, s, s}));
                    EXPECT_EQ(shape(trace.at("abstraction.goal" + n)), (Shape{B, 1, s, s}));
                    EXPECT_EQ(shape(trace.at("reward.hidden" + n)), (Shape{B, W, s, s}));
                    if (l >= 2)
                    {
                        EXPECT_EQ(shape(trace.at("reward.hidden_own" + n)), (Shape{B, W, s, s}));
                    }
                    if (l < L)
                        EXPECT_EQ(shape(trace.at("reward.abstracted" + n)), (Shape{B, W, s, s}));
                    else
                        EXPECT_FALSE(trace.has("reward.abstracted" + n));
                    EXPECT_EQ(shape(trace.at("reward" + n)), (Shape{B, F, s, s}));
                    EXPECT_EQ(shape(trace.at("reward.padded" + n)), (Shape{B, F, s + 2, s + 2}));
                    EXPECT_EQ(shape(trace.at("value" + n)), (Shape{B, 1, s, s}));
                }
                EXPECT_EQ(shape(trace.at("value.padded")), (Shape{B, L, s + 2, s + 2}));
                // Level-1 is the centre crop of the input; the goal maps are max-pooled copies.
                const std::int64_t lo = S / 2 - s / 2;
                EXPECT_TRUE(torch::equal(trace.at("abstraction.occ1"), batch.occupancy.narrow(2, lo, s).narrow(3, lo, s)));
                EXPECT_FLOAT_EQ(trace.at("abstraction.goal" + std::to_string(L)).sum().item<float>(), float(B));
                // The abstracted features are zero outside the inner block [m, s-m).
                auto abstracted = trace.at("reward.abstracted1");
                const std::int64_t m = s / 4;
                EXPECT_EQ(abstracted.narrow(2, 0, m).abs().sum().item<float>(), 0.0f);
                EXPECT_EQ(abstracted.narrow(3, s - m, m).abs().sum().item<float>(), 0.0f);
                EXPECT_GT(abstracted.narrow(2, m, s - 2 * m).narrow(3, m, s - 2 * m).abs().sum().item<float>(), 0.0f);
            }
        }
    }
}

TEST(NetworksShapes, RejectsWrongInputs)
{
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVIN2D, 16));
    auto batch = randomBatch(2, 16, 1);
    EXPECT_THROW(net->forward(batch.occupancy.narrow(2, 0, 8), batch.goal), avin::InputError);
    EXPECT_THROW(net->forward(batch.occupancy, batch.goal.narrow(0, 0, 1)), avin::InputError);
    EXPECT_THROW(net->forward(batch.occupancy.to(torch::kLong), batch.goal), avin::InputError);
    EXPECT_THROW(net->forward(batch.occupancy.squeeze(1), batch.goal), avin::InputError);
}

TEST(NetworksShapes, ParameterCounts)
{
    // VIN: hidden 2*150*9 + 150, reward 150, Bellman kernels 2 * 9*9, policy 9*8.
    EXPECT_EQ(makeNetwork(NetworkConfig::defaults(Arch::VIN, 32))->parameterCount(), 2850 + 150 + 162 + 72);
    EXPECT_EQ(makeNetwork(NetworkConfig::defaults(Arch::HVIN, 32))->parameterCount(), 3 * (2850 + 150 + 162) + 72);
    // AVIN-2D, S = 32, features 1/2/6, width 150, A_q = 9.
    const std::int64_t abstraction = (1 * 2 * 9 + 2) + (2 * 6 * 9 + 6);
    const std::int64_t hidden = (2 * 150 * 9 + 150) + (3 * 150 * 9 + 150) + (7 * 150 * 9 + 150);
    const std::int64_t fuse = 2 * (300 * 150 + 150);
    const std::int64_t down = 2 * (150 * 150 * 9 + 150);
    const std::int64_t reward = 150 * (1 + 2 + 6);
    const std::int64_t qReward = 9 * 9 * (1 + 2 + 6);
    const std::int64_t avin = abstraction + hidden + fuse + down + reward + qReward + 81 + 72;
    EXPECT_EQ(makeNetwork(NetworkConfig::defaults(Arch::AVIN2D, 32))->parameterCount(), avin);
    auto perLevel = NetworkConfig::defaults(Arch::AVIN2D, 32);
    perLevel.sharedTransition = false;
    EXPECT_EQ(makeNetwork(perLevel)->parameterCount(), avin + 2 * 81);
}

// ------------------------------------------------------------------------- equivalence --
// The forward pass evaluates some layers in an algebraically equal but cheaper form (composed
// 1x1 convolutions, the fusion split, one block-diagonal Bellman convolution for all levels).
// Check each against the paper's literal layer, on the recorded stages.
namespace
{
    torch::nn::Conv2d child(PlanningNetwork &net, const std::string &name)
    {
        auto module = std::dynamic_pointer_cast<torch::nn::Conv2dImpl>(net->named_children()[name]);
        if (!module)
            throw std::runtime_error("no conv child " + name);
        return torch::nn::Conv2d(module);
    }

    void randomiseTransitions(PlanningNetwork &net)
    {
        torch::NoGradGuard noGrad;
        for (const auto &item : net->named_parameters())
            if (item.key().find("transition") != std::string::npos)
                item.value().copy_(0.1 * torch::randn_like(item.value()));
    }
}  // namespace

TEST(NetworksEquivalence, FastPathsMatchTheLiteralLayers)
{
    torch::NoGradGuard noGrad;
    auto batch = randomBatch(3, 32, 8);
    {
        torch::manual_seed(1);
        auto net = makeNetwork(NetworkConfig::defaults(Arch::VIN, 32));
        auto trace = net->trace(batch.occupancy, batch.goal);
        auto literal = child(net, "reward")(trace.at("reward.hidden"));
        EXPECT_TRUE(torch::allclose(literal, trace.at("reward"), 1e-4, 1e-5));
    }
    for (bool shared : {true, false})
    {
        SCOPED_TRACE(shared ? "shared transition" : "per-level transition");
        auto config = NetworkConfig::defaults(Arch::AVIN2D, 32);
        config.sharedTransition = shared;
        torch::manual_seed(2);
        auto net = makeNetwork(config);
        randomiseTransitions(net);
        auto trace = net->trace(batch.occupancy, batch.goal);
        const int L = config.levels;
        const std::int64_t A = config.qChannels;
        for (int l = 2; l <= L; ++l)
        {
            const std::string n = std::to_string(l), prev = std::to_string(l - 1);
            // H_l = conv 1x1 ([H'_l, D_{l-1}]) with the 300-channel stack, as in the paper's figure.
            auto stacked = torch::cat({trace.at("reward.hidden_own" + n), trace.at("reward.abstracted" + prev)}, 1);
            EXPECT_TRUE(torch::allclose(child(net, "fuse" + n)(stacked), trace.at("reward.hidden" + n), 1e-4, 1e-4)) << n;
        }
        // The last Bellman update, level by level: V_l = max_a conv([R_l, V_l], [w_R, w_V]).
        auto params = net->named_parameters();
        auto paddedValues = trace.at("value.padded");
        for (int l = 1; l <= L; ++l)
        {
            const std::string n = std::to_string(l);
            auto transition = params["transition"];
            auto wV = shared ? transition : transition.narrow(0, (l - 1) * A, A);
            auto kernel = torch::cat({params["q_reward" + n], wV}, 1);
            auto input = torch::cat({trace.at("reward.padded" + n), paddedValues.narrow(1, l - 1, 1)}, 1);
            auto literal = std::get<0>(torch::conv2d(input, kernel).max(1, true));
            EXPECT_TRUE(torch::allclose(literal, trace.at("value" + n), 1e-4, 1e-5)) << "level " << n;
        }
    }
}

// ------------------------------------------------------------------------------ padding --
TEST(NetworksPadding, RewardPaddingByHand)
{
    // s = 4 (m = 1), 2 levels. Level-2 has two features whose mean is M[i][j] = 10 i + j + 1.
    LevelPadding padding(4, 2);
    auto r1 = torch::arange(1, 17, torch::kFloat).view({1, 1, 4, 4});
    auto base = (10 * torch::arange(4).view({4, 1}) + torch::arange(4).view({1, 4})).to(torch::kFloat);
    auto r2 = torch::stack({base, base + 2}).unsqueeze(0);  // [1, 2, 4, 4]
    auto padded = padding.padRewards({r1, r2});
    ASSERT_EQ(padded.size(), 2u);
    // Ring cell (p, q) reads coarse cell (m + floor((p-1)/2), m + floor((q-1)/2)).
    auto expected1 = matrix({{1, 2, 2, 3, 3, 4},
                             {11, 1, 2, 3, 4, 14},
                             {11, 5, 6, 7, 8, 14},
                             {21, 9, 10, 11, 12, 24},
                             {21, 13, 14, 15, 16, 24},
                             {31, 32, 32, 33, 33, 34}});
    expectEqual(padded[0][0][0], expected1, "level-1 padded reward");
    // The top level is padded with zeros, every feature channel.
    for (int f = 0; f < 2; ++f)
    {
        auto expected2 = torch::zeros({6, 6});
        expected2.narrow(0, 1, 4).narrow(1, 1, 4).copy_(r2[0][f]);
        expectEqual(padded[1][0][f], expected2, "level-2 padded reward, feature " + std::to_string(f));
    }
    // Multi-feature lower level: the same ring value in every channel.
    auto r1two = torch::cat({r1, -r1}, 1);
    auto paddedTwo = padding.padRewards({r1two, r2});
    expectEqual(paddedTwo[0][0][1][0], expected1[0], "feature 1, top ring");
    EXPECT_FLOAT_EQ(paddedTwo[0][0][1][1][1].item<float>(), -1.0f);
}

TEST(NetworksPadding, ValueExchangeAndPaddingByHand)
{
    // s = 4 (m = 1), 3 levels. The 50s and 99s in the blocks must be overwritten.
    LevelPadding padding(4, 3);
    auto v1 = matrix({{1, 5, 2, 0}, {3, 4, 90, 1}, {0, 0, 7, 8}, {60, 2, 3, 5}});
    auto v2 = matrix({{7, 1, 2, 3}, {4, 50, 50, 11}, {12, 50, 50, 13}, {14, 15, 16, 10}});
    auto v3 = matrix({{20, 21, 22, 23}, {24, 99, 99, 25}, {26, 99, 99, 27}, {28, 29, 30, 31}});
    auto values = torch::stack({v1, v2, v3}).unsqueeze(0);  // [1, 3, 4, 4]

    auto exchanged = padding.exchangeValues(values);
    expectEqual(exchanged[0][0], v1, "level-1 after exchange");
    // Level-2's block = max-pool of level 1: [[5, 90], [60, 8]].
    expectEqual(exchanged[0][1], matrix({{7, 1, 2, 3}, {4, 5, 90, 11}, {12, 60, 8, 13}, {14, 15, 16, 10}}),
                "level-2 after exchange");
    // Level-3's block = max-pool of the updated level 2 (7, 90, 60, 16; the old 50s would win).
    expectEqual(exchanged[0][2], matrix({{20, 21, 22, 23}, {24, 7, 90, 25}, {26, 60, 16, 27}, {28, 29, 30, 31}}),
                "level-3 after exchange");

    auto padded = padding.padValues(exchanged);
    ASSERT_EQ(shape(padded), (Shape{1, 3, 6, 6}));
    expectEqual(padded[0][0],
                matrix({{7, 1, 1, 2, 2, 3},
                        {4, 1, 5, 2, 0, 11},
                        {4, 3, 4, 90, 1, 11},
                        {12, 0, 0, 7, 8, 13},
                        {12, 60, 2, 3, 5, 13},
                        {14, 15, 15, 16, 16, 10}}),
                "level-1 padded values");
    expectEqual(padded[0][1],
                matrix({{20, 21, 21, 22, 22, 23},
                        {24, 7, 1, 2, 3, 25},
                        {24, 4, 5, 90, 11, 25},
                        {26, 12, 60, 8, 13, 27},
                        {26, 14, 15, 16, 10, 27},
                        {28, 29, 29, 30, 30, 31}}),
                "level-2 padded values");
    auto top = torch::zeros({6, 6});
    top.narrow(0, 1, 4).narrow(1, 1, 4).copy_(exchanged[0][2]);
    expectEqual(padded[0][2], top, "level-3 padded values");

    // The fused path used in the forward pass gives the same, for a random batch too.
    EXPECT_TRUE(torch::equal(padding.exchangeAndPad(values), padded));
    torch::manual_seed(3);
    auto random = torch::randn({5, 3, 8, 8});
    LevelPadding padding8(8, 3);
    EXPECT_TRUE(torch::equal(padding8.exchangeAndPad(random), padding8.padValues(padding8.exchangeValues(random))));
}

TEST(NetworksPadding, RejectsBadLevelSize)
{
    EXPECT_THROW(LevelPadding(6, 3), avin::InputError);
    EXPECT_THROW(LevelPadding(2, 3), avin::InputError);
}

// ---------------------------------------------------------------- gradients, determinism --
TEST(NetworksGradients, ReachEveryParameter)
{
    std::vector<NetworkConfig> configs;
    for (Arch arch : ALL_ARCHS)
        configs.push_back(NetworkConfig::defaults(arch, 16));
    auto perLevel = NetworkConfig::defaults(Arch::AVIN2D, 32);
    perLevel.sharedTransition = false;
    configs.push_back(perLevel);
    configs.push_back(NetworkConfig::defaults(Arch::AVIN2D, 32, 4));
    for (const auto &config : configs)
    {
        SCOPED_TRACE(avin::learning::archName(config.arch) + " S=" + std::to_string(config.mapSize) +
                     " L=" + std::to_string(config.levels));
        torch::manual_seed(5);
        auto net = makeNetwork(config);
        auto batch = randomBatch(4, config.mapSize, 2);
        auto backward = [&] {
            net->zero_grad();
            torch::nn::functional::cross_entropy(net->forward(batch.occupancy, batch.goal), batch.labels).backward();
        };
        // At the zero init of the transition kernels V does not yet depend on neighbouring
        // values: only the finest level's kernel and what reaches the policy without any kernel
        // (the reward path near the robot) get gradient; every grad is still defined.
        backward();
        for (const auto &item : net->named_parameters())
        {
            ASSERT_TRUE(item.value().grad().defined()) << item.key();
            const std::string &key = item.key();
            if (key == "transition" || key == "transition1" || key == "policy.weight" || key == "hidden1.weight")
            {
                EXPECT_GT(item.value().grad().abs().sum().item<double>(), 0.0) << key;
            }
        }
        // Once the kernels move away from zero (after the first optimiser step) every parameter
        // gets gradient: the inter-level paths all work.
        {
            torch::NoGradGuard noGrad;
            for (const auto &item : net->named_parameters())
                if (item.key().find("transition") != std::string::npos)
                    item.value().copy_(0.05 * torch::randn_like(item.value()));
        }
        backward();
        for (const auto &item : net->named_parameters())
            EXPECT_GT(item.value().grad().abs().sum().item<double>(), 0.0) << item.key();
    }
}

TEST(NetworksDeterminism, SameSeedSameOutput)
{
    for (Arch arch : ALL_ARCHS)
    {
        SCOPED_TRACE(avin::learning::archName(arch));
        auto config = NetworkConfig::defaults(arch, 16);
        auto batch = randomBatch(3, 16, 4);
        torch::manual_seed(11);
        auto a = makeNetwork(config);
        torch::manual_seed(11);
        auto b = makeNetwork(config);
        auto outA = a->forward(batch.occupancy, batch.goal);
        EXPECT_TRUE(torch::equal(outA, b->forward(batch.occupancy, batch.goal)));
        EXPECT_TRUE(torch::equal(outA, a->forward(batch.occupancy, batch.goal)));
        torch::manual_seed(12);
        auto c = makeNetwork(config);
        EXPECT_FALSE(torch::equal(outA, c->forward(batch.occupancy, batch.goal)));
    }
}

TEST(NetworksDeterminism, BatchedEqualsPerSample)
{
    // Samples do not interact, whatever the batch size (the layout switches at batch 16), and
    // inference mode gives the same logits as a graph-building forward.
    for (Arch arch : ALL_ARCHS)
    {
        SCOPED_TRACE(avin::learning::archName(arch));
        torch::manual_seed(17);
        auto net = makeNetwork(NetworkConfig::defaults(arch, 16));
        auto batch = randomBatch(16, 16, 10);
        auto batched = net->forward(batch.occupancy, batch.goal);
        c10::InferenceMode inference;
        for (std::int64_t i = 0; i < 16; i += 5)
        {
            auto single = net->forward(batch.occupancy.narrow(0, i, 1), batch.goal.narrow(0, i, 1));
            EXPECT_TRUE(torch::allclose(single, batched.narrow(0, i, 1), 1e-4, 1e-5)) << "sample " << i;
        }
    }
}

TEST(NetworksDeterminism, SaveLoadThroughTheBase)
{
    // torch::save / torch::load work on the type-erased holder: same outputs after a round trip.
    auto config = NetworkConfig::defaults(Arch::AVIN2D, 16);
    config.sharedTransition = false;
    torch::manual_seed(21);
    PlanningNetwork saved = makeNetwork(config);
    std::stringstream stream;
    torch::save(saved, stream);
    torch::manual_seed(22);
    PlanningNetwork loaded = makeNetwork(config);
    torch::load(loaded, stream);
    auto batch = randomBatch(2, 16, 6);
    EXPECT_TRUE(torch::equal(saved->forward(batch.occupancy, batch.goal), loaded->forward(batch.occupancy, batch.goal)));
}

// ----------------------------------------------------------------------------- training --
TEST(NetworksTraining, RmspropReducesTheLossOnFixedSamples)
{
    auto batch = randomBatch(64, 16, 9);
    for (Arch arch : ALL_ARCHS)
    {
        SCOPED_TRACE(avin::learning::archName(arch));
        torch::manual_seed(13);
        auto net = makeNetwork(NetworkConfig::defaults(arch, 16));
        torch::optim::RMSprop optimizer(net->parameters(), torch::optim::RMSpropOptions(1e-3).eps(1e-6));
        double first = 0.0, last = 0.0;
        for (int step = 0; step < 30; ++step)
        {
            optimizer.zero_grad();
            auto loss = torch::nn::functional::cross_entropy(net->forward(batch.occupancy, batch.goal), batch.labels);
            loss.backward();
            optimizer.step();
            (step == 0 ? first : last) = loss.item<double>();
        }
        EXPECT_LT(last, 0.9 * first) << "first " << first << ", last " << last;
    }
}

TEST(NetworksConfig, BaselinePolicyInputDefaultsToTheStartCellAndOldDescriptionsKeepTheirs)
{
    using Arch = NetworkConfig::Arch;
    using Input = NetworkConfig::PolicyInput;
    for (auto arch : {Arch::VIN, Arch::HVIN})
    {
        const auto c = NetworkConfig::defaults(arch, 32);
        EXPECT_EQ(c.policyInput, Input::StartQ) << archName(arch);
        EXPECT_EQ(c.describe().at("policy_input"), "start_q");
        EXPECT_EQ(NetworkConfig::fromDescription(c.describe()), c);
        // A description written before the key (the models shipped until then) reads as it was built.
        auto old = c.describe();
        old.erase("policy_input");
        EXPECT_EQ(NetworkConfig::fromDescription(old).policyInput, Input::NeighbourValues);
        auto bad = c.describe();
        bad["policy_input"] = "start_v";
        EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
        // The policy's width follows: the start cell's Q channels, or the 9 neighbour values.
        for (auto input : {Input::StartQ, Input::NeighbourValues})
        {
            auto config = c;
            config.policyInput = input;
            auto net = makeNetwork(config);
            ForwardTrace trace;
            const auto occupancy = torch::zeros({2, 1, 32, 32}), goal = torch::zeros({2, 1, 32, 32});
            const auto out = net->run(occupancy, goal, &trace);
            EXPECT_EQ(out.logits.sizes().vec(), (std::vector<std::int64_t>{2, 8}));
            EXPECT_EQ(trace.stages.at("policy.input").size(1), input == Input::StartQ ? config.qChannels : 9);
        }
    }
    // AVIN reads the neighbour values (the paper) and has no such key.
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVIN2D, 32).policyInput, Input::NeighbourValues);
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVIN2D, 32).describe().count("policy_input"), 0u);
    auto avin = NetworkConfig::defaults(Arch::AVIN2D, 32).describe();
    avin["policy_input"] = "start_q";
    EXPECT_THROW(NetworkConfig::fromDescription(avin), avin::InputError);
}
