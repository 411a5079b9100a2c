// Tests of AVIN-SE2 (the paper's "3D" network): config, shapes of every stage at 32 and 64, the
// cyclic-orientation and inter-level padding by hand, the footprint transform against the
// lattice's collision model (Level-1, cell for cell) and the pinned coarse-level wheel cells,
// gradients, the heading selection of the policy input, Model integration. Whole file: a few s.
// A disabled speed test: --gtest_also_run_disabled_tests --gtest_filter='*AvinSe2Speed*'.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <malloc.h>
#include <time.h>
#include <unistd.h>

#include <ATen/Context.h>
#include <torch/csrc/autograd/profiler.h>

#include "avin/data/rollout.h"
#include "avin/grid/error.h"
#include "avin/learning/model.h"
#include "avin/learning/network_config.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"
#include "avin_se2.h"

using avin::grid::CellOffset;
using avin::learning::AvinSe2;
using avin::learning::ForwardTrace;
using avin::learning::makeNetwork;
using avin::learning::NetworkConfig;
using avin::learning::OrientedLevelPadding;
using Arch = NetworkConfig::Arch;

namespace
{
    using Shape = std::vector<std::int64_t>;

    Shape shape(const torch::Tensor &tensor)
    {
        return tensor.sizes().vec();
    }

    struct Se2Batch
    {
        torch::Tensor occupancy, goal, heading, labels;
    };

    /// Random windows (density 0.1) with one goal per sample (value goal heading + 1), random
    /// start headings and random labels 0..9.
    Se2Batch randomSe2Batch(std::int64_t batch, std::int64_t S, std::uint64_t seed)
    {
        torch::manual_seed(seed);
        Se2Batch b;
        b.occupancy = (torch::rand({batch, 1, S, S}) < 0.1).to(torch::kFloat);
        b.goal = torch::zeros({batch, 1, S, S});
        auto cells = torch::randint(0, S * S, {batch}, torch::kLong);
        auto goalHeading = torch::randint(0, 16, {batch}, torch::kLong);
        for (std::int64_t i = 0; i < batch; ++i)
        {
            const std::int64_t cell = cells[i].item<std::int64_t>();
            b.goal[i][0][cell / S][cell % S] = static_cast<float>(goalHeading[i].item<std::int64_t>() + 1);
        }
        b.heading = torch::randint(0, 16, {batch}, torch::kLong);
        b.labels = torch::randint(0, 10, {batch}, torch::kLong);
        return b;
    }

    avin::learning::AvinSe2Impl &se2(avin::learning::PlanningNetwork &net)
    {
        return dynamic_cast<avin::learning::AvinSe2Impl &>(*net);
    }

    std::vector<CellOffset> sorted(std::vector<CellOffset> cells)
    {
        std::sort(cells.begin(), cells.end());
        return cells;
    }

    std::string cellsText(const std::vector<CellOffset> &cells)
    {
        std::string text;
        for (const auto &c : cells)
            text += "(" + std::to_string(c.dx) + "," + std::to_string(c.dy) + ")";
        return text;
    }
}  // namespace

// ------------------------------------------------------------------------------- config --
TEST(AvinSe2Config, PaperDefaults)
{
    const auto c = NetworkConfig::defaults(Arch::AVINSE2, 32);
    EXPECT_EQ(c.levels, 3);
    EXPECT_EQ(c.levelSize(), 8);
    EXPECT_EQ(c.K, 15);
    EXPECT_EQ(c.levelFeatures, (std::vector<int>{1, 5, 10}));
    EXPECT_EQ(c.numOrientations, 16);
    EXPECT_EQ(c.levelOrientations(1), 16);
    EXPECT_EQ(c.levelOrientations(2), 8);
    EXPECT_EQ(c.levelOrientations(3), 4);
    EXPECT_EQ(c.numActions, 10);
    EXPECT_EQ(c.qChannels, 10);
    EXPECT_EQ(c.features, 150);
    EXPECT_EQ(c.footprint, "centauro");
    EXPECT_DOUBLE_EQ(c.resolution, 0.2);
    EXPECT_TRUE(c.sharedTransition);
    EXPECT_TRUE(c.isSE2());
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVINSE2, 64).K, 30);
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVINSE2, 64).levelSize(), 16);
    EXPECT_EQ(avin::learning::archName(Arch::AVINSE2), "AVINSE2");
    EXPECT_EQ(avin::learning::parseArch("avin-se2"), Arch::AVINSE2);
    EXPECT_EQ(avin::learning::parseArch("AVIN3D"), Arch::AVINSE2);
    // The 2D defaults are unchanged.
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVIN2D, 32).numActions, 8);
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVIN2D, 32).levelFeatures, (std::vector<int>{1, 2, 6}));
}

TEST(AvinSe2Config, Validation)
{
    auto expectInvalid = [](NetworkConfig c, const std::string &field) {
        try
        {
            c.validate();
            ADD_FAILURE() << "accepted an invalid " << field;
        }
        catch (const avin::InputError &e)
        {
            EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        }
    };
    const auto base = NetworkConfig::defaults(Arch::AVINSE2, 32);
    auto c = base;
    c.numOrientations = 10;  // not a multiple of 2^(levels-1) = 4
    expectInvalid(c, "orientations");
    c = base;
    c.levels = 4;  // S = 32 with 4 levels: s = 4 is fine for the maps, but 16 / 8 = 2 orientations: valid
    c.levelFeatures = {1, 5, 10, 10};
    EXPECT_NO_THROW(c.validate());
    c.numOrientations = 8;  // 8 / 8 = 1 orientation at the top level
    expectInvalid(c, "orientations");
    c = base;
    c.numActions = 8;
    expectInvalid(c, "actions");
    c = base;
    c.footprint = "pr2";
    expectInvalid(c, "footprint");
    c = base;
    c.resolution = 0.0;
    expectInvalid(c, "resolution");
    c = base;
    c.resolution = std::nan("");
    expectInvalid(c, "resolution");
    c = base;
    c.levelFeatures = {1, 5};
    expectInvalid(c, "level_features");
    EXPECT_THROW(NetworkConfig::defaults(Arch::AVINSE2, 24), avin::InputError);  // not a multiple of 16
}

TEST(AvinSe2Config, DescriptionRoundTrip)
{
    auto c = NetworkConfig::defaults(Arch::AVINSE2, 64);
    c.K = 7;
    c.numOrientations = 8;
    c.resolution = 0.25;
    c.sharedTransition = false;
    c.levelFeatures = {1, 3, 4};
    const auto d = c.describe();
    EXPECT_EQ(d.at("arch"), "AVINSE2");
    EXPECT_EQ(d.at("orientations"), "8");
    EXPECT_EQ(d.at("footprint"), "centauro");
    EXPECT_EQ(d.at("resolution"), "0.25");
    EXPECT_EQ(d.at("actions"), "10");
    const auto back = NetworkConfig::fromDescription(d);
    EXPECT_EQ(back, c);
    EXPECT_EQ(back.describe(), d);
    EXPECT_DOUBLE_EQ(back.resolution, 0.25);
    EXPECT_EQ(NetworkConfig::defaults(Arch::AVINSE2, 32).describe().at("resolution"), "0.2");
    // An awkward resolution survives the text form bit for bit.
    c.resolution = 0.1 + 0.2;
    EXPECT_EQ(NetworkConfig::fromDescription(c.describe()).resolution, c.resolution);

    // Missing keys take the SE(2) defaults, except footprint_context: a description without it
    // was written before the key existed (no context); bad values are rejected.
    auto before = NetworkConfig::defaults(Arch::AVINSE2, 32);
    EXPECT_TRUE(before.footprintContext);
    EXPECT_EQ(before.describe().at("footprint_context"), "true");
    before.footprintContext = false;
    EXPECT_EQ(before.describe().count("footprint_context"), 0u);  // as in descriptions from before the key
    EXPECT_EQ(NetworkConfig::fromDescription({{"arch", "AVINSE2"}, {"map_size", "32"}}), before);
    EXPECT_TRUE(NetworkConfig::fromDescription({{"arch", "AVINSE2"}, {"map_size", "32"}, {"footprint_context", "true"}})
                    .footprintContext);
    EXPECT_THROW(NetworkConfig::fromDescription({{"arch", "AVINSE2"}, {"map_size", "32"}, {"footprint_context", "yes"}}),
                 avin::InputError);
    EXPECT_THROW(NetworkConfig::fromDescription({{"arch", "AVIN2D"}, {"map_size", "32"}, {"footprint_context", "true"}}),
                 avin::InputError);
    auto bad = d;
    bad["resolution"] = "0.2x";
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    bad = d;
    bad["resolution"] = "inf";
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    bad = d;
    bad["orientations"] = "sixteen";
    EXPECT_THROW(NetworkConfig::fromDescription(bad), avin::InputError);
    // SE(2) keys are unknown to the 2D networks.
    auto twoD = NetworkConfig::defaults(Arch::AVIN2D, 32).describe();
    twoD["orientations"] = "16";
    EXPECT_THROW(NetworkConfig::fromDescription(twoD), avin::InputError);
}

// ------------------------------------------------------------------------------- shapes --
TEST(AvinSe2Shapes, EveryStageAt32And64)
{
    torch::NoGradGuard noGrad;
    const std::int64_t B = 2;
    for (std::int64_t S : {32, 64})
    {
        SCOPED_TRACE("S=" + std::to_string(S));
        const auto config = NetworkConfig::defaults(Arch::AVINSE2, S);
        torch::manual_seed(0);
        auto net = makeNetwork(config);
        EXPECT_EQ(net->name(), "AVINSE2");
        EXPECT_TRUE(net->needsHeading());
        auto batch = randomSe2Batch(B, S, 1);
        ForwardTrace trace = net->trace(batch.occupancy, batch.goal, batch.heading);
        const std::int64_t s = S / 4, P = s + 2, L = 3;
        const std::int64_t widths[] = {60, 120, 150};
        // Footprint context: Level-1's reach (3 cells), Level-2's (1), none at the top level.
        const std::int64_t margins[] = {3, 1, 0};
        std::int64_t images = 0;
        for (int l = 1; l <= L; ++l)
        {
            const std::string n = std::to_string(l);
            const std::int64_t F = config.levelFeatures[static_cast<std::size_t>(l - 1)];
            const std::int64_t O = config.levelOrientations(l);
            const std::int64_t C = l == 1 ? 1 : F;
            const std::int64_t side = S >> (l - 1);
            images += O;
            const std::int64_t wide = s + 2 * margins[l - 1];
            EXPECT_EQ(se2(net).contextMargin(l), margins[l - 1]);
            EXPECT_EQ(shape(trace.at("abstraction.map" + n)), (Shape{B, C, side, side}));
            EXPECT_EQ(shape(trace.at("abstraction.occ" + n)), (Shape{B, C, wide, wide}));
            EXPECT_EQ(shape(trace.at("abstraction.goal" + n)), (Shape{B, 1, wide, wide}));
            EXPECT_EQ(shape(trace.at("reward.hidden" + n)), (Shape{B, widths[l - 1], wide, wide}));
            if (l >= 2)
                EXPECT_EQ(shape(trace.at("reward.hidden_own" + n)), (Shape{B, widths[l - 1], wide, wide}));
            if (l < L)
                EXPECT_EQ(shape(trace.at("reward.abstracted" + n)), (Shape{B, widths[l - 1], s, s}));
            EXPECT_EQ(shape(trace.at("reward.raw" + n)), (Shape{B, F * O, wide, wide}));
            EXPECT_EQ(shape(trace.at("reward" + n)), (Shape{B, F, O, s, s}));
            EXPECT_EQ(shape(trace.at("reward.rolled" + n)), (Shape{B * O, 3 * F, P, P}));
            EXPECT_EQ(shape(trace.at("value" + n)), (Shape{B, O, s, s}));
        }
        EXPECT_EQ(images, 28);
        EXPECT_EQ(shape(trace.at("value.rolled")), (Shape{B * images, 3, P, P}));
        EXPECT_EQ(shape(trace.at("policy.input")), (Shape{B, 10}));
        EXPECT_EQ(shape(trace.at("logits")), (Shape{B, 10}));
        EXPECT_TRUE(torch::isfinite(trace.at("logits")).all().item<bool>());
        // The goal heading code (1..16) passes the max-pools unchanged (Level-3 covers the window).
        EXPECT_TRUE(torch::equal(trace.at("abstraction.goal3").amax({1, 2, 3}), batch.goal.amax({1, 2, 3})));

        auto out = net->run(batch.occupancy, batch.goal, batch.heading, nullptr);
        EXPECT_EQ(shape(out.values), (Shape{B, L, s, s}));
        ASSERT_EQ(out.orientedValues.size(), 3u);
        EXPECT_EQ(shape(out.orientedValues[1]), (Shape{B, 8, s, s}));
        EXPECT_TRUE(torch::equal(out.values.select(1, 2), out.orientedValues[2].amax(1)));
    }
}

TEST(AvinSe2Shapes, RejectsMissingOrBadHeadings)
{
    torch::NoGradGuard noGrad;
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    auto b = randomSe2Batch(2, 32, 3);
    EXPECT_THROW(net->run(b.occupancy, b.goal), avin::InputError);
    EXPECT_THROW(net->forward(b.occupancy, b.goal), avin::InputError);
    EXPECT_THROW(net->forward(b.occupancy, b.goal, torch::Tensor()), avin::InputError);
    EXPECT_THROW(net->forward(b.occupancy, b.goal, torch::tensor({0, 16}, torch::kLong)), avin::InputError);
    EXPECT_THROW(net->forward(b.occupancy, b.goal, torch::tensor({-1, 0}, torch::kLong)), avin::InputError);
    EXPECT_THROW(net->forward(b.occupancy, b.goal, torch::tensor({0}, torch::kLong)), avin::InputError);
    EXPECT_THROW(net->forward(b.occupancy, b.goal, torch::tensor({0.0f, 1.0f})), avin::InputError);
    EXPECT_NO_THROW(net->forward(b.occupancy, b.goal, torch::tensor({0, 15}, torch::kInt32)));
}

TEST(AvinSe2Shapes, ParameterCount)
{
    // Counted by hand from the layer list (weights + biases).
    auto conv = [](std::int64_t in, std::int64_t out, std::int64_t k, bool bias) { return in * out * k * k + (bias ? out : 0); };
    const std::int64_t A = 10;
    std::int64_t expected = 0;
    expected += conv(1, 5, 3, true) + conv(5, 10, 3, true);                           // abstraction
    expected += conv(2, 10, 5, true) + conv(10, 30, 3, true) + conv(30, 60, 3, true);  // Level-1
    expected += conv(60, 1 * 16, 1, false) + conv(60, 60, 3, true);                   // R1, D1
    expected += conv(6, 90, 5, true) + conv(90, 120, 3, true) + conv(180, 120, 1, true);  // Level-2
    expected += conv(120, 5 * 8, 1, false) + conv(120, 120, 3, true);                      // R2, D2
    expected += conv(11, 150, 3, true) + conv(270, 150, 1, true) + conv(150, 10 * 4, 1, false);
    expected += A * (1 + 5 + 10) * 27 + A * 27;  // q_reward per level, shared transition
    expected += 10 * 10;                         // policy
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    EXPECT_EQ(net->parameterCount(), expected);
}

// ------------------------------------------------------------------------------ padding --
namespace
{
    /// Level-1: 4 orientations, Level-2: 2, s = 4 (m = 1, padded side 6). V1(o, i, j) =
    /// 100 o + 10 i + j, V2(o, i, j) = 1000 + 100 o + 10 i + j, flat [1, 4*16 + 2*16].
    torch::Tensor handValues()
    {
        std::vector<float> v;
        for (int o = 0; o < 4; ++o)
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j)
                    v.push_back(static_cast<float>(100 * o + 10 * i + j));
        for (int o = 0; o < 2; ++o)
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j)
                    v.push_back(static_cast<float>(1000 + 100 * o + 10 * i + j));
        return torch::tensor(v).view({1, -1});
    }
}  // namespace

TEST(AvinSe2Padding, CyclicOrientationAndRingByHand)
{
    OrientedLevelPadding padding(4, {4, 2});
    EXPECT_EQ(padding.totalOrientations(), 6);
    auto rolled = padding.rollValues(handValues());  // [6, 3, 6, 6]: images (L1 o 0..3, L2 o 0..1)
    ASSERT_EQ(shape(rolled), (Shape{6, 3, 6, 6}));
    auto at = [&](int image, int d, int p, int q) { return rolled[image][d][p][q].item<float>(); };
    // Level-1, orientation 0: its d = 0 plane is orientation 3 (cyclic), d = 2 is orientation 1.
    EXPECT_FLOAT_EQ(at(0, 0, 1, 1), 300);  // V1(3, 0, 0)
    EXPECT_FLOAT_EQ(at(0, 1, 1, 1), 0);    // V1(0, 0, 0)
    EXPECT_FLOAT_EQ(at(0, 2, 4, 3), 132);  // V1(1, 3, 2)
    // Level-1, orientation 3: d = 2 wraps to orientation 0.
    EXPECT_FLOAT_EQ(at(3, 2, 2, 3), 12);   // V1(0, 1, 2)
    EXPECT_FLOAT_EQ(at(3, 0, 2, 3), 212);  // V1(2, 1, 2)
    // Ring cells read Level-2 at orientation o / 2 of the (wrapped) plane and the coarse cell
    // (m + floor((p-1)/2), m + floor((q-1)/2)):
    EXPECT_FLOAT_EQ(at(0, 0, 0, 0), 1100);  // plane o = 3 -> Level-2 o = 1, cell (0, 0)
    EXPECT_FLOAT_EQ(at(0, 1, 0, 0), 1000);  // plane o = 0 -> Level-2 o = 0, cell (0, 0)
    EXPECT_FLOAT_EQ(at(3, 2, 5, 2), 1031);  // plane o = 0 -> Level-2 o = 0, cell (3, 1)
    EXPECT_FLOAT_EQ(at(1, 1, 0, 3), 1002);  // plane o = 1 -> Level-2 o = 0, cell (0, 2)
    EXPECT_FLOAT_EQ(at(2, 1, 3, 5), 1123);  // plane o = 2 -> Level-2 o = 1, cell (2, 3)
    EXPECT_FLOAT_EQ(at(1, 2, 5, 5), 1133);  // plane o = 2 -> Level-2 o = 1, cell (3, 3)
    // Level-2 (images 4, 5): cyclic over its 2 orientations, zero ring (top level).
    EXPECT_FLOAT_EQ(at(4, 0, 1, 1), 1100);  // orientation 0's d = 0 plane is orientation 1
    EXPECT_FLOAT_EQ(at(4, 2, 1, 1), 1100);  // ... and so is its d = 2 plane
    EXPECT_FLOAT_EQ(at(5, 2, 4, 4), 1033);  // orientation 1's d = 2 plane is orientation 0
    EXPECT_FLOAT_EQ(at(5, 1, 0, 2), 0);
    EXPECT_FLOAT_EQ(at(4, 0, 5, 5), 0);
    // Every interior plane of Level-1 is the orientation (o + d - 1) mod 4.
    auto v1 = handValues().narrow(1, 0, 64).view({4, 4, 4});
    for (int o = 0; o < 4; ++o)
        for (int d = 0; d < 3; ++d)
            EXPECT_TRUE(torch::equal(rolled[o][d].narrow(0, 1, 4).narrow(1, 1, 4), v1[(o + d + 3) % 4])) << o << " " << d;
}

TEST(AvinSe2Padding, FineToCoarseReplacesTheBlockWithThePairMax)
{
    OrientedLevelPadding padding(4, {4, 2});
    auto exchanged = padding.exchangeValues(handValues());
    auto v2 = exchanged.narrow(1, 64, 32).view({2, 4, 4});
    // Block [1, 3)^2 of Level-2 orientation o: max of Level-1 over orientations {2o, 2o+1} and
    // the 2x2 cells (it replaces the coarse value even where that was larger).
    EXPECT_FLOAT_EQ(v2[0][1][1].item<float>(), 111);  // V1(1, 1, 1)
    EXPECT_FLOAT_EQ(v2[0][1][2].item<float>(), 113);  // V1(1, 1, 3)
    EXPECT_FLOAT_EQ(v2[0][2][1].item<float>(), 131);  // V1(1, 3, 1)
    EXPECT_FLOAT_EQ(v2[1][2][2].item<float>(), 333);  // V1(3, 3, 3)
    EXPECT_FLOAT_EQ(v2[1][1][2].item<float>(), 313);
    // Outside the block: unchanged.
    EXPECT_FLOAT_EQ(v2[0][0][0].item<float>(), 1000);
    EXPECT_FLOAT_EQ(v2[1][3][3].item<float>(), 1133);
    EXPECT_FLOAT_EQ(v2[1][0][2].item<float>(), 1102);
    // Level-1 itself is unchanged.
    EXPECT_TRUE(torch::equal(exchanged.narrow(1, 0, 64), handValues().narrow(1, 0, 64)));
    // exchangeAndRoll = rollValues(exchangeValues(.)).
    EXPECT_TRUE(torch::equal(padding.exchangeAndRoll(handValues()), padding.rollValues(exchanged)));
}

TEST(AvinSe2Padding, RewardRingIsTheMeanOverTheCoarseFeatures)
{
    OrientedLevelPadding padding(4, {4, 2});
    torch::manual_seed(5);
    auto r1 = torch::rand({2, 2, 4, 4, 4});  // B = 2, F = 2
    auto r2 = torch::rand({2, 3, 2, 4, 4});  // F = 3
    auto rolled = padding.rollRewards({r1, r2});
    ASSERT_EQ(rolled.size(), 2u);
    ASSERT_EQ(shape(rolled[0]), (Shape{2 * 4, 3 * 2, 6, 6}));
    ASSERT_EQ(shape(rolled[1]), (Shape{2 * 2, 3 * 3, 6, 6}));
    const int b = 1;
    auto img = [&](int level, int o) { return rolled[static_cast<std::size_t>(level)][b * (level == 0 ? 4 : 2) + o]; };
    // Level-1 orientation 0, d = 0 (orientation 3), feature 1 interior.
    EXPECT_FLOAT_EQ(img(0, 0)[0 * 2 + 1][2][3].item<float>(), r1[b][1][3][1][2].item<float>());
    // Level-1 orientation 3, d = 2 (orientation 0), feature 0 interior.
    EXPECT_FLOAT_EQ(img(0, 3)[2 * 2 + 0][4][1].item<float>(), r1[b][0][0][3][0].item<float>());
    // Ring: the mean over Level-2's 3 features at orientation 3 / 2 = 1, cell (0, 0), in every feature.
    auto coarseMean = [&](int o, int i, int j) { return r2[b].select(1, o).select(1, i).select(1, j).mean().item<float>(); };
    const float ring = coarseMean(1, 0, 0);
    EXPECT_NEAR(img(0, 0)[0 * 2 + 0][0][0].item<float>(), ring, 1e-6);
    EXPECT_NEAR(img(0, 0)[0 * 2 + 1][0][0].item<float>(), ring, 1e-6);
    // Ring of orientation 2 (d = 1 of image 2) at (5, 2): Level-2 orientation 1, cell (3, 1).
    EXPECT_NEAR(img(0, 2)[1 * 2 + 1][5][2].item<float>(), coarseMean(1, 3, 1), 1e-6);
    EXPECT_NEAR(img(0, 1)[2 * 2 + 0][2][0].item<float>(), coarseMean(1, 1, 0), 1e-6);  // plane 2: (m + 0, m - 1)
    // Level-2: cyclic, zero ring.
    EXPECT_FLOAT_EQ(img(1, 1)[2 * 3 + 2][1][1].item<float>(), r2[b][2][0][0][0].item<float>());
    EXPECT_FLOAT_EQ(img(1, 1)[0][0][3].item<float>(), 0.0f);
}

// ---------------------------------------------------------------------------- footprint --
TEST(AvinSe2Footprint, Level1CellsAreTheLatticePoseCells)
{
    const auto config = NetworkConfig::defaults(Arch::AVINSE2, 32);
    auto net = makeNetwork(config);
    const avin::search::SE2LatticeGeometry geometry(avin::grid::Footprint::centauro(), 0.2, 16);
    for (int h = 0; h < 16; ++h)
    {
        const auto ours = sorted(se2(net).footprintCells(1)[static_cast<std::size_t>(h)]);
        const auto lattice = sorted(geometry.poseCells(h));
        EXPECT_EQ(ours, lattice) << "heading " << h << ": " << cellsText(ours) << " vs " << cellsText(lattice);
        EXPECT_GE(ours.size(), 4u);
    }
}

TEST(AvinSe2Footprint, Level1TransformMatchesTheCollisionModelCellForCell)
{
    torch::NoGradGuard noGrad;
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    auto geometry = std::make_shared<const avin::search::SE2LatticeGeometry>(avin::grid::Footprint::centauro(), 0.2, 16);
    const int W = 30, H = 26;
    for (std::uint64_t seed : {1u, 2u, 3u})
    {
        torch::manual_seed(seed);
        avin::grid::OccupancyGrid grid(W, H, 0.2);
        auto occ = (torch::rand({H, W}) < 0.12);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                grid.set(x, y, occ[y][x].item<bool>());
        const avin::search::SE2LatticeEnvironment env(grid, geometry);

        // Indicator of the occupied cells (row = y, col = x) in each of the 16 orientation
        // channels; random positive weights on them so the sum is checked, not only its support.
        auto weights = torch::rand({16, H, W}) + 0.5;
        auto reward = (occ.to(torch::kFloat).unsqueeze(0) * weights).unsqueeze(0);  // [1, 16, H, W]
        auto transformed = se2(net).footprintTransform(1, reward)[0];
        const int reach = 3;
        int collisions = 0, freePoses = 0;
        for (int h = 0; h < 16; ++h)
        {
            const auto &cells = geometry->poseCells(h);
            for (int y = reach; y < H - reach; ++y)
                for (int x = reach; x < W - reach; ++x)
                {
                    const float value = transformed[h][y][x].item<float>();
                    const bool collides = !env.poseValid(x, y, h);
                    ASSERT_EQ(value > 0.0f, collides) << "pose (" << x << ", " << y << ", " << h << ")";
                    float sum = 0.0f;
                    for (const auto &c : cells)
                        sum += reward[0][h][y + c.dy][x + c.dx].item<float>();
                    ASSERT_NEAR(value, sum, 1e-5) << "pose (" << x << ", " << y << ", " << h << ")";
                    (collides ? collisions : freePoses) += 1;
                }
        }
        EXPECT_GT(collisions, 500);
        EXPECT_GT(freePoses, 500);
    }
}

TEST(AvinSe2Footprint, CoarseLevelWheelCellsArePinned)
{
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    // Level-2 (0.4 m cells, 8 orientations at (2o + 0.5) * 22.5 deg): even o the diagonal
    // neighbours, odd o the 4-neighbour cross. Level-3 (0.8 m, 4 orientations at
    // (4p + 1.5) * 22.5 deg): the cross at every orientation. Every wheel centre lies >= 0.13
    // cells from a cell boundary, so no box straddles one.
    const std::vector<CellOffset> diagonal{{-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
    const std::vector<CellOffset> cross{{0, -1}, {-1, 0}, {1, 0}, {0, 1}};
    const auto &level2 = se2(net).footprintCells(2);
    ASSERT_EQ(level2.size(), 8u);
    for (int o = 0; o < 8; ++o)
        EXPECT_EQ(sorted(level2[static_cast<std::size_t>(o)]), sorted(o % 2 == 0 ? diagonal : cross))
            << "Level-2 orientation " << o << ": " << cellsText(level2[static_cast<std::size_t>(o)]);
    const auto &level3 = se2(net).footprintCells(3);
    ASSERT_EQ(level3.size(), 4u);
    for (int o = 0; o < 4; ++o)
        EXPECT_EQ(sorted(level3[static_cast<std::size_t>(o)]), sorted(cross)) << "Level-3 orientation " << o;
}

TEST(AvinSe2Footprint, WheelOnACoarseCellBoundaryCountsInEveryCellItsBoxOverlaps)
{
    // One wheel 0.4 m ahead of the base. Level-3 cells are 0.8 m: from the base at the cell
    // centre the wheel centre lies exactly on the boundary between the base cell and the next
    // one, and its box straddles it: both cells count (the lattice's shared-area rule, not a
    // rounding that picks one side). At Level-2 (0.4 m cells) it is inside the next cell.
    const avin::grid::Footprint oneWheel("one", {avin::grid::WheelBox{0.4, 0.0, 0.0, 0.03, 0.03}});
    // 16 orientations at scale 4: orientation 0 at exactly 0 rad.
    auto level3 = avin::learning::levelFootprintCells(oneWheel, 0.2, 16, 16, 4);
    EXPECT_EQ(sorted(level3[0]), (std::vector<CellOffset>{{0, 0}, {1, 0}}));
    EXPECT_EQ(sorted(level3[4]), (std::vector<CellOffset>{{0, 0}, {0, 1}}));  // 90 deg
    EXPECT_EQ(sorted(level3[8]), (std::vector<CellOffset>{{-1, 0}, {0, 0}}));  // 180 deg
    auto level2 = avin::learning::levelFootprintCells(oneWheel, 0.2, 16, 16, 2);
    EXPECT_EQ(sorted(level2[0]), (std::vector<CellOffset>{{1, 0}}));
    // The mean-angle convention: 8 orientations at scale 1, orientation 0 at 11.25 deg.
    auto mean = avin::learning::levelFootprintCells(oneWheel, 0.2, 16, 8, 1);
    EXPECT_EQ(sorted(mean[0]), (std::vector<CellOffset>{{2, 0}}));  // (0.5 + 1.96, 0.5 + 0.39)
    EXPECT_THROW(avin::learning::levelFootprintCells(oneWheel, 0.2, 16, 6, 1), avin::InputError);
}

TEST(AvinSe2Footprint, TransformIsFixedAndPerOrientation)
{
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    // A single unit reward at feature 0, orientation 5, cell (4, 4) of a Level-1 map: the
    // transform is 1 exactly at the base cells whose pose at orientation 5 has a wheel there.
    auto raw = torch::zeros({1, 16, 9, 9});
    raw[0][5][4][4] = 1.0f;
    auto out = se2(net).footprintTransform(1, raw)[0];
    for (int o = 0; o < 16; ++o)
        if (o != 5)
            EXPECT_EQ(out[o].abs().sum().item<float>(), 0.0f) << o;
    const auto &cells = se2(net).footprintCells(1)[5];
    EXPECT_FLOAT_EQ(out[5].sum().item<float>(), static_cast<float>(cells.size()));
    for (const auto &c : cells)
        EXPECT_FLOAT_EQ(out[5][4 - c.dy][4 - c.dx].item<float>(), 1.0f);
    // Not a parameter: nothing of it is learned or saved.
    for (const auto &p : net->named_parameters())
        EXPECT_EQ(p.key().find("footprint"), std::string::npos) << p.key();
    EXPECT_TRUE(net->named_buffers().is_empty());
}

TEST(AvinSe2Footprint, ContextMarginOnlyDropsTheOuterRing)
{
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    torch::manual_seed(4);
    auto raw = torch::rand({2, 16, 14, 14});
    const auto inner = se2(net).footprintTransform(1, raw, 3);
    ASSERT_EQ(shape(inner), (Shape{2, 16, 8, 8}));
    EXPECT_TRUE(torch::allclose(inner, se2(net).footprintTransform(1, raw).narrow(2, 3, 8).narrow(3, 3, 8)));
    EXPECT_THROW(se2(net).footprintTransform(1, raw, 4), avin::InputError);   // beyond Level-1's reach (3)
    EXPECT_THROW(se2(net).footprintTransform(2, torch::rand({1, 40, 10, 10}), 2), avin::InputError);  // Level-2's is 1
    EXPECT_THROW(se2(net).footprintTransform(1, raw, -1), avin::InputError);
}

TEST(AvinSe2Footprint, ContextLetsEdgePosesSeeObstaclesUnderTheirWheelsBeyondTheBlock)
{
    torch::NoGradGuard noGrad;
    // Level-1's block is window cells [12, 20) (S = 32, s = 8). The pose at the block's east edge,
    // window (19, 16), heading 2 (45 deg): a wheel at (+3, 0) stands on window cell (22, 16),
    // 3 cells beyond the block. An obstacle there must make that pose's Level-1 reward
    // different - with footprint context; without it, Level-1 cannot see outside its block.
    const avin::search::SE2LatticeGeometry geometry(avin::grid::Footprint::centauro(), 0.2, 16);
    const int h = 2, px = 19, py = 16;
    CellOffset outside{0, 0};
    for (const auto &c : geometry.poseCells(h))
        if (px + c.dx >= 20)
            outside = c;
    ASSERT_GE(px + outside.dx, 20) << "no wheel of heading " << h << " reaches beyond the block";
    for (bool context : {true, false})
    {
        SCOPED_TRACE(context ? "with context" : "without context");
        auto config = NetworkConfig::defaults(Arch::AVINSE2, 32);
        config.footprintContext = context;
        torch::manual_seed(6);
        auto net = makeNetwork(config);
        auto occupancy = torch::zeros({2, 1, 32, 32});
        occupancy[1][0][py + outside.dy][px + outside.dx] = 1.0f;  // sample 1: the obstacle
        auto goal = torch::zeros({2, 1, 32, 32});
        goal.select(2, 5).select(2, 7).fill_(3.0f);
        const auto heading = torch::tensor({0, 0}, torch::kLong);
        const auto trace = net->trace(occupancy, goal, heading);
        const auto reward = trace.at("reward1");  // [B, 1, 16, 8, 8]
        const int bx = px - 12, by = py - 12;     // the pose in block coordinates
        const float free = reward[0][0][h][by][bx].item<float>(), blocked = reward[1][0][h][by][bx].item<float>();
        if (!context)
        {
            EXPECT_TRUE(torch::equal(reward[0], reward[1])) << "Level-1 saw a cell outside its block";
            continue;
        }
        EXPECT_GT(std::abs(blocked - free), 1e-4f);
        // And the reward of that pose is the sum of the raw rewards of its real wheel cells.
        const auto raw = trace.at("reward.raw1");  // [B, 16, 14, 14], window cell (x, y) at (x - 9, y - 9)
        for (int b = 0; b < 2; ++b)
        {
            float sum = 0.0f;
            for (const auto &c : geometry.poseCells(h))
                sum += raw[b][h][py + c.dy - 9][px + c.dx - 9].item<float>();
            EXPECT_NEAR(reward[b][0][h][by][bx].item<float>(), sum, 1e-4) << "sample " << b;
        }
    }
}

// --------------------------------------------------------------------------- gradients --
TEST(AvinSe2Gradients, ReachEveryParameter)
{
    for (bool shared : {true, false})
    {
        SCOPED_TRACE(shared ? "shared transition" : "per-level transition");
        auto config = NetworkConfig::defaults(Arch::AVINSE2, 32);
        config.sharedTransition = shared;
        torch::manual_seed(2);
        auto net = makeNetwork(config);
        // The transition starts at zero: give it a value so that its gradient (through V) is a
        // generic one, as after the first training step.
        {
            torch::NoGradGuard noGrad;
            for (auto &p : net->named_parameters())
                if (p.key() == "transition")
                    p.value().uniform_(-0.1, 0.1);
        }
        auto b = randomSe2Batch(8, 32, 7);
        auto logits = net->forward(b.occupancy, b.goal, b.heading);
        torch::nn::functional::cross_entropy(logits, b.labels).backward();
        int count = 0;
        for (const auto &p : net->named_parameters())
        {
            ++count;
            ASSERT_TRUE(p.value().grad().defined()) << p.key();
            EXPECT_TRUE(torch::isfinite(p.value().grad()).all().item<bool>()) << p.key();
            EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.0f) << p.key();
        }
        EXPECT_EQ(count, static_cast<int>(net->parameters().size()));
        EXPECT_GE(count, 30);
    }
    // From the zero initialisation the transition gets a gradient too (V of the first update
    // is non-zero).
    torch::manual_seed(2);
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    auto b = randomSe2Batch(8, 32, 7);
    torch::nn::functional::cross_entropy(net->forward(b.occupancy, b.goal, b.heading), b.labels).backward();
    for (const auto &p : net->named_parameters())
        if (p.key() == "transition")
            EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.0f);
}

// ------------------------------------------------------------------------------ policy --
TEST(AvinSe2Policy, StartHeadingSelectsTheTenNeighbourStates)
{
    torch::NoGradGuard noGrad;
    torch::manual_seed(4);
    auto net = makeNetwork(NetworkConfig::defaults(Arch::AVINSE2, 32));
    auto b = randomSe2Batch(3, 32, 9);
    b.heading = torch::tensor({0, 15, 6}, torch::kLong);
    auto trace = net->trace(b.occupancy, b.goal, b.heading);
    const auto &input = trace.at("policy.input");
    const auto &v = trace.at("value1");  // [B, 16, 8, 8]
    const int c = 4;
    for (int i = 0; i < 3; ++i)
    {
        const int h = static_cast<int>(b.heading[i].item<std::int64_t>());
        for (int a = 0; a < 8; ++a)  // moves at the start heading: (dx, dy) = col, row offsets
            EXPECT_FLOAT_EQ(input[i][a].item<float>(),
                            v[i][h][c + avin::search::MOVE_DY[static_cast<std::size_t>(a)]]
                             [c + avin::search::MOVE_DX[static_cast<std::size_t>(a)]]
                                 .item<float>())
                << i << " " << a;
    }
    // Turns: the start cell at heading -1 (action 8) and +1 (action 9), cyclic.
    EXPECT_FLOAT_EQ(input[0][8].item<float>(), v[0][15][c][c].item<float>());
    EXPECT_FLOAT_EQ(input[0][9].item<float>(), v[0][1][c][c].item<float>());
    EXPECT_FLOAT_EQ(input[1][8].item<float>(), v[1][14][c][c].item<float>());
    EXPECT_FLOAT_EQ(input[1][9].item<float>(), v[1][0][c][c].item<float>());
    EXPECT_FLOAT_EQ(input[2][0].item<float>(), v[2][6][c][c + 1].item<float>());  // +x
    EXPECT_FLOAT_EQ(input[2][2].item<float>(), v[2][6][c + 1][c].item<float>());  // +y
    // The heading changes the logits (the values differ per orientation).
    auto other = net->forward(b.occupancy, b.goal, torch::tensor({8, 7, 14}, torch::kLong));
    EXPECT_FALSE(torch::allclose(other, trace.at("logits")));
    // Batched = per sample.
    for (int i = 0; i < 3; ++i)
    {
        auto one = net->forward(b.occupancy.narrow(0, i, 1), b.goal.narrow(0, i, 1), b.heading.narrow(0, i, 1));
        EXPECT_TRUE(torch::allclose(one[0], trace.at("logits")[i], 1e-4, 1e-5)) << i;
    }
}

// ------------------------------------------------------------------------------- model --
TEST(AvinSe2Model, CreateSaveLoadAndWindows)
{
    const auto config = NetworkConfig::defaults(Arch::AVINSE2, 32);
    const auto model = avin::learning::Model::create(config, 11);
    EXPECT_EQ(model.config(), config);

    // Windows from the dataset code: the goal cell carries goal heading + 1.
    avin::grid::OccupancyGrid map(48, 48, 0.2);
    for (int i = 10; i < 30; ++i)
        map.set(i, 20, true);
    avin::data::WindowBatch windows;
    windows.resize(32, 2);
    avin::data::fillWindow(map, {24, 24, 3}, {30, 28, 7}, true, windows, 0);
    avin::data::fillWindow(map, {20, 30, 15}, {18, 33, 0}, true, windows, 1);
    EXPECT_FLOAT_EQ(windows.goalAt(0)[(16 + 4) * 32 + 16 + 6], 8.0f);
    EXPECT_FLOAT_EQ(windows.goalAt(1)[(16 + 3) * 32 + 16 - 2], 1.0f);
    EXPECT_EQ(windows.heading, (std::vector<int>{3, 15}));

    std::vector<float> logits;
    model.logits(windows, logits);
    ASSERT_EQ(logits.size(), 20u);
    std::vector<int> actions;
    model.act(windows, actions);
    ASSERT_EQ(actions.size(), 2u);
    for (int b = 0; b < 2; ++b)
    {
        const auto begin = logits.begin() + 10 * b;
        EXPECT_EQ(actions[static_cast<std::size_t>(b)], std::max_element(begin, begin + 10) - begin);
    }
    avin::learning::Model::ValueLevels values;
    model.values(windows, values);
    EXPECT_EQ(values.batch, 2);
    EXPECT_EQ(values.levels, 3);
    EXPECT_EQ(values.side, 8);

    // The heading matters: another start heading, other logits.
    auto turned = windows;
    turned.heading = {11, 7};
    std::vector<float> turnedLogits;
    model.logits(turned, turnedLogits);
    EXPECT_NE(turnedLogits, logits);
    auto broken = windows;
    broken.heading.clear();
    EXPECT_THROW(model.logits(broken, logits), avin::InputError);

    const std::string path = (std::filesystem::temp_directory_path() /
                              ("avin_se2_model_" + std::to_string(::getpid()) + ".pt"))
                                 .string();
    model.save(path);
    const auto loaded = avin::learning::Model::load(path, &config);
    std::vector<float> loadedLogits;
    loaded.logits(windows, loadedLogits);
    EXPECT_EQ(loadedLogits, logits);
    const auto other = avin::learning::Model::create(config, 12);
    std::vector<float> otherLogits;
    other.logits(windows, otherLogits);
    EXPECT_NE(otherLogits, logits);
    const auto twoD = NetworkConfig::defaults(Arch::AVIN2D, 32);
    EXPECT_THROW(avin::learning::Model::load(path, &twoD), avin::InputError);
    std::remove(path.c_str());
}

// --------------------------------------------------------------------------------- speed --
// Not part of the suite (timing on a shared machine): run with
//   avin_learning_tests --gtest_also_run_disabled_tests --gtest_filter='*AvinSe2Speed*'
TEST(AvinSe2Speed, DISABLED_TrainStepAndLatency)
{
    // As the tools do at start-up (DESIGN.md, platform facts): no mmap/trim for large tensors.
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    // 32 x 32 also without footprint context (what it costs, in the same process).
    for (const auto &[S, context] : std::vector<std::pair<std::int64_t, bool>>{{32, true}, {32, false}, {64, true}})
    {
        auto config = NetworkConfig::defaults(Arch::AVINSE2, S);
        config.footprintContext = context;
        std::printf("footprint context %s\n", context ? "on" : "off");
        torch::manual_seed(1);
        auto net = makeNetwork(config);
        torch::optim::RMSprop optimiser(net->parameters(), torch::optim::RMSpropOptions(1e-3).eps(1e-6));
        {
            torch::set_num_threads(2);
            const std::int64_t B = 128;
            auto b = randomSe2Batch(B, S, 3);
            const int reps = S == 32 ? 6 : 2;
            double best = 1e9, total = 0.0;
            for (int r = 0; r < reps + 1; ++r)
            {
                const auto t0 = Clock::now();
                optimiser.zero_grad();
                auto loss = torch::nn::functional::cross_entropy(net->forward(b.occupancy, b.goal, b.heading), b.labels);
                loss.backward();
                optimiser.step();
                const double t = seconds(t0, Clock::now());
                if (r > 0)  // the first step warms up
                {
                    best = std::min(best, t);
                    total += t;
                }
            }
            std::printf("AVINSE2 S=%ld train step batch %ld, 2 threads: best %.1f ms (%.0f samples/s), mean %.1f ms (%.0f samples/s)\n",
                        static_cast<long>(S), static_cast<long>(B), 1e3 * best, B / best, 1e3 * total / reps,
                        B * reps / total);
        }
        {
            torch::set_num_threads(1);
            c10::InferenceMode guard;
            auto b = randomSe2Batch(1, S, 4);
            const int reps = S == 32 ? 200 : 50;
            std::vector<double> times;
            for (int r = 0; r < reps + 5; ++r)
            {
                const auto t0 = Clock::now();
                auto logits = net->forward(b.occupancy, b.goal, b.heading);
                (void)logits.argmax(1).item<std::int64_t>();
                if (r >= 5)
                    times.push_back(seconds(t0, Clock::now()));
            }
            std::sort(times.begin(), times.end());
            std::printf("AVINSE2 S=%ld batch-1 forward, 1 thread: median %.3f ms, min %.3f ms\n", static_cast<long>(S),
                        1e3 * times[times.size() / 2], 1e3 * times.front());
        }
    }
    torch::set_num_threads(1);
}

// A disabled profile of one AVIN-SE2 training step (32 x 32, batch 128, one thread): the thread's CPU
// time in forward and backward, the Bellman convolution of the VI module alone at the same shape,
// and with AVIN_PROFILE_TRACE=<file> a Chrome trace of one step (LibTorch's profiler; its durations
// are wall time, so run it on a quiet machine). AVIN_PROFILE_MKLDNN=0 switches oneDNN off.
//   avin_learning_tests --gtest_also_run_disabled_tests --gtest_filter='*AvinSe2Speed*StepProfile*'
TEST(AvinSe2Speed, DISABLED_StepProfile)
{
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    const auto threadCpu = [] {
        timespec t{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
        return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
    };
    if (const char *mkldnn = std::getenv("AVIN_PROFILE_MKLDNN"))
        at::globalContext().setUserEnabledMkldnn(std::string(mkldnn) != "0");
    torch::set_num_threads(1);
    const auto config = NetworkConfig::defaults(Arch::AVINSE2, 32);
    torch::manual_seed(1);
    auto net = makeNetwork(config);
    torch::optim::RMSprop optimiser(net->parameters(), torch::optim::RMSpropOptions(1e-3).eps(1e-6));
    const auto b = randomSe2Batch(128, 32, 3);
    const auto wall = [] { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); };
    const auto step = [&] {
        optimiser.zero_grad();
        const double t0 = threadCpu(), w0 = wall();
        auto loss = torch::nn::functional::cross_entropy(net->forward(b.occupancy, b.goal, b.heading), b.labels);
        const double t1 = threadCpu(), w1 = wall();
        loss.backward();
        const double t2 = threadCpu(), w2 = wall();
        optimiser.step();
        return std::array<double, 5>{t1 - t0, t2 - t1, threadCpu() - t0, w1 - w0, w2 - w1};
    };
    for (int r = 0; r < 6; ++r)
    {
        const auto t = step();
        std::printf("step %d%s: forward %.0f ms, backward %.0f ms, step %.0f ms of thread CPU; forward %.0f ms, "
                    "backward %.0f ms of wall time\n",
                    r, r == 0 ? " (warm-up)" : "", 1e3 * t[0], 1e3 * t[1], 1e3 * t[2], 1e3 * t[3], 1e3 * t[4]);
    }
    if (const char *trace = std::getenv("AVIN_PROFILE_TRACE"))
    {
        torch::autograd::profiler::RecordProfile guard(trace);
        step();
    }
    // The VI module's Bellman convolution alone: rolled value maps [B x 28 images, 3, 10, 10] -> 10 Q maps.
    auto rolled = torch::randn({128 * 28, 3, 10, 10}, torch::requires_grad());
    auto weight = torch::randn({10, 3, 3, 3}, torch::requires_grad());
    for (int r = 0; r < 4; ++r)
    {
        const double t0 = threadCpu();
        auto q = torch::conv2d(rolled, weight);
        const double t1 = threadCpu();
        q.backward(torch::ones_like(q));
        std::printf("Bellman convolution alone: forward %.1f ms, backward %.1f ms of thread CPU\n", 1e3 * (t1 - t0),
                    1e3 * (threadCpu() - t1));
    }
}
