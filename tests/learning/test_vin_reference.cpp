// The VIN module against an independent reference: with hand-set weights it is exact value
// iteration, so its robot-centred rollouts must follow shortest paths that a plain BFS confirms.
// This pins the mechanics the trained baselines rely on (reward convs, K Bellman updates with the
// 3x3 transition kernel, the policy over the start's neighbour values, the shifting window, the
// rollout and its stop rules), independently of any training.
#include <gtest/gtest.h>

#include <deque>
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
