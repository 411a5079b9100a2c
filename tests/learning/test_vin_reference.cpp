// The VIN module against an independent reference: with hand-set weights it is exact value
// iteration, so its robot-centred rollouts must follow shortest paths that a plain BFS confirms.
// This pins the mechanics the trained baselines rely on (reward convs, K Bellman updates with the
// 3x3 transition kernel, the policy over the start's neighbour values, the shifting window, the
// rollout and its stop rules), independently of any training.
#include <gtest/gtest.h>

#include <deque>
#include <map>
#include <vector>

#include "avin/data/dataset.h"
#include "avin/data/rollout.h"
#include "avin/learning/model.h"
#include "avin/search/grid2d.h"
#include "model_impl.h"

using namespace avin;
using namespace avin::learning;

namespace
{
    /** 4-connected BFS step count from @p s to @p g (-1 if unreachable): the reference. */
    int bfsSteps4(const grid::OccupancyGrid &map, const data::Pose &s, const data::Pose &g)
    {
        const int W = map.width(), H = map.height();
        std::vector<int> dist(static_cast<std::size_t>(W) * H, -1);
        std::deque<std::pair<int, int>> open{{s.x, s.y}};
        dist[static_cast<std::size_t>(s.y) * W + s.x] = 0;
        const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
        while (!open.empty())
        {
            const auto [x, y] = open.front();
            open.pop_front();
            if (x == g.x && y == g.y)
                return dist[static_cast<std::size_t>(y) * W + x];
            for (int k = 0; k < 4; ++k)
            {
                const int nx = x + dx[k], ny = y + dy[k];
                if (nx < 0 || ny < 0 || nx >= W || ny >= H || map.occupied(nx, ny))
                    continue;
                int &d = dist[static_cast<std::size_t>(ny) * W + nx];
                if (d < 0)
                {
                    d = dist[static_cast<std::size_t>(y) * W + x] + 1;
                    open.emplace_back(nx, ny);
                }
            }
        }
        return -1;
    }

    /** Sets a VIN's weights so that it computes value iteration with 4-connected moves:
     *  reward -1 on free cells, -1e5 on obstacles, +100 on the goal cell (the "stay" action collects
     *  it every remaining iteration); V_k(x) = R(x) + max over {stay, 4 moves} of V_{k-1}(x'); the policy
     *  logit of a straight move is the value of the cell it leads to, 0 for the diagonal moves. */
    void setValueIterationWeights(Model &model)
    {
        torch::NoGradGuard noGrad;
        auto params = model.impl()->net->named_parameters();
        for (auto &p : params)
            p.value().zero_();
        auto hiddenW = params["hidden.weight"], hiddenB = params["hidden.bias"];
        hiddenW[0][0][1][1] = -1e5 + 1;  // occupancy channel, centre tap
        hiddenW[0][1][1][1] = 101.0;     // goal channel, centre tap
        hiddenB[0] = -1.0;
        params["reward.weight"][0][0][0][0] = 1.0;
        auto qReward = params["q_reward"], transition = params["transition"];
        const int stay = search::NUM_MOVES_2D;  // the ninth Bellman channel
        for (int a = 0; a <= stay; ++a)
        {
            qReward[a][0][1][1] = 1.0;  // R at the cell itself
            if (a < stay && (search::MOVE_DX[a] == 0 || search::MOVE_DY[a] == 0))
                transition[a][0][1 + search::MOVE_DY[a]][1 + search::MOVE_DX[a]] = 1.0;  // V(x + move), row = y
            else
                transition[a][0][1][1] = 1.0;  // stay (the diagonal channels repeat it: no diagonal moves)
        }
        auto policy = params["policy.weight"];  // [8 actions, 3x3 neighbour values, row-major]
        for (int a = 0; a < search::NUM_MOVES_2D; ++a)
            if (search::MOVE_DX[a] == 0 || search::MOVE_DY[a] == 0)
                policy[a][(1 + search::MOVE_DY[a]) * 3 + (1 + search::MOVE_DX[a])] = 1.0;
    }
}  // namespace

TEST(VinReference, HandSetWeightsAreValueIterationAndRolloutsFollowBfsShortestPaths)
{
    // The paper's 32-cell window (K = 40) on 16x16 maps: the goal never leaves the robot-centred
    // window, so every reachable goal within K - 10 steps must be reached on a shortest path. (On
    // 32x32 maps a detour can shift the goal out of sight: that is the window's design.)
    auto cfg = NetworkConfig::defaults(NetworkConfig::Arch::VIN, 32);
    cfg.features = 1;
    cfg.policyInput = NetworkConfig::PolicyInput::NeighbourValues;  // the hand-set policy reads values
    Model model = Model::create(cfg, 1);
    setValueIterationWeights(model);

    data::GenerateOptions g;
    g.size = 16;
    g.numEnvironments = 20;
    g.threads = 1;
    g.seed = 11;
    const data::Dataset ds = data::generateDataset(g);

    std::vector<data::RolloutTask> tasks;
    std::vector<int> reference;
    for (const auto &env : ds.environments)
        for (const auto &task : env.tasks)
        {
            const int d = bfsSteps4(env.map, env.start, task.goal);
            // Within K - 10 steps the goal term dominates every value; always within 2 x the
            // expert's actions (each diagonal step is two straight ones through free cells).
            if (d < 1 || d > cfg.K - 10)
                continue;
            tasks.push_back({&env.map, env.start, task.goal, 2 * static_cast<int>(task.path.size() - 1), task.cost});
            reference.push_back(d);
        }
    ASSERT_GE(tasks.size(), 100u) << "too few tasks to say anything";

    data::RolloutOptions ro;
    ro.windowSize = cfg.mapSize;
    const auto results = data::rollout(tasks, model.policy(), ro);
    ASSERT_EQ(results.size(), tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i)
    {
        EXPECT_EQ(results[i].outcome, data::RolloutOutcome::Success)
            << "task " << i << ": " << data::outcomeName(results[i].outcome);
        EXPECT_EQ(results[i].steps, reference[i]) << "task " << i << ": not a shortest 4-connected path";
        for (std::size_t k = 1; k < results[i].path.size(); ++k)
        {
            const int dx = results[i].path[k].x - results[i].path[k - 1].x, dy = results[i].path[k].y - results[i].path[k - 1].y;
            EXPECT_EQ(std::abs(dx) + std::abs(dy), 1) << "task " << i << " step " << k << ": not a straight move";
        }
    }
}

// The optimised VIN (composed reward convs, the native value conv, the float-only max backward,
// the start cell's Q from its 3 x 3 neighbourhood only) against the plain formulation written with
// stock ATen ops: same logits and the same gradient for every parameter, with random weights (the
// transition kernel included) and random windows, for both policy inputs.
class VinGradients : public ::testing::TestWithParam<NetworkConfig::PolicyInput>
{
};

TEST_P(VinGradients, EqualThePlainFormulation)
{
    auto cfg = NetworkConfig::defaults(NetworkConfig::Arch::VIN, 16);
    cfg.policyInput = GetParam();
    torch::manual_seed(5);
    Model model = Model::create(cfg, 5);
    auto net = model.impl()->net;
    net->train();
    std::map<std::string, torch::Tensor> p;
    {
        torch::NoGradGuard noGrad;
        for (auto &kv : net->named_parameters())
        {
            kv.value().copy_(torch::randn_like(kv.value()) * 0.3);
            p[kv.key()] = kv.value();
        }
    }
    ASSERT_EQ(p.size(), 6u);
    const std::int64_t B = 6, S = cfg.mapSize;
    const auto occupancy = (torch::rand({B, 1, S, S}) < 0.2).to(torch::kFloat);
    auto goal = torch::zeros({B, 1, S, S});
    for (std::int64_t b = 0; b < B; ++b)
        goal[b][0][(3 * b + 1) % S][(5 * b + 2) % S] = 1.0f;
    const auto labels = torch::randint(0, cfg.numActions, {B}, torch::kLong);

    auto logits = net->forward(occupancy, goal);
    torch::nn::functional::cross_entropy(logits, labels).backward();

    // The plain formulation on leaf copies of the same parameters.
    std::map<std::string, torch::Tensor> q;
    for (const auto &[name, value] : p)
        q[name] = value.detach().clone().requires_grad_(true);
    const auto input = torch::cat({occupancy, goal}, 1);
    auto hidden = torch::conv2d(input, q["hidden.weight"], q["hidden.bias"], 1, 1);
    auto reward = torch::conv2d(hidden, q["reward.weight"]);
    auto qr = torch::conv2d(reward, q["q_reward"], {}, 1, 1);
    auto value = std::get<0>(qr.max(1, true));
    for (int k = 1; k < cfg.K; ++k)
        value = std::get<0>((qr + torch::conv2d(value, q["transition"], {}, 1, 1)).max(1, true));
    const std::int64_t c = S / 2;
    torch::Tensor policyInput;
    if (cfg.policyInput == NetworkConfig::PolicyInput::NeighbourValues)
        policyInput = value.select(1, 0).narrow(1, c - 1, 3).narrow(2, c - 1, 3).reshape({B, 9});
    else  // one more full Bellman update, read at the start cell
        policyInput = (qr + torch::conv2d(value, q["transition"], {}, 1, 1)).select(3, c).select(2, c);
    auto plainLogits = torch::linear(policyInput, q["policy.weight"]);
    torch::nn::functional::cross_entropy(plainLogits, labels).backward();

    const double scale = plainLogits.abs().max().item<double>();
    EXPECT_LT((logits - plainLogits).abs().max().item<double>(), 1e-4 * scale + 1e-5);
    for (const auto &[name, value] : p)
    {
        ASSERT_TRUE(value.grad().defined()) << name;
        const auto &reference = q[name].grad();
        const double norm = reference.abs().max().item<double>();
        EXPECT_GT(norm, 0.0) << name << ": the reference gradient is zero, the check says nothing";
        EXPECT_LT((value.grad() - reference).abs().max().item<double>(), 1e-3 * norm + 1e-7)
            << name << ": gradients differ (max |reference| " << norm << ")";
    }
}

INSTANTIATE_TEST_SUITE_P(VinReference, VinGradients,
                         ::testing::Values(NetworkConfig::PolicyInput::NeighbourValues, NetworkConfig::PolicyInput::StartQ),
                         [](const auto &info) {
                             return std::string(info.param == NetworkConfig::PolicyInput::StartQ ? "StartQ" : "NeighbourValues");
                         });
