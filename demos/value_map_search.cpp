// value_map_search: the AVIN value map as the heuristic of your own search. A self-contained A* over
// the 8-connected grid of a map (written here, not the library's), run twice: with the octile
// distance and with learning::ValueMap::costToGo (the network's values, calibrated to cells). Prints
// the expansions and path cost of each; the value map is not admissible, so the second search is a
// greedy-leaning A* whose cost may exceed the optimum.
//
//   value_map_search [map.yaml [model.pt [x0 y0 x1 y1]]]     (metres)
//   defaults: maps/tb3_sandbox.yaml at 0.2 m cells, models/avin2d_grid2d_32.pt (+ .calib.json),
//             (-1.9, 0.1) -> (1.9, 0.1)
//
// Uses only the Torch-free public headers of avin_learning (model.h, value_map.h) and avin_grid.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include "avin/grid/map_io.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"

namespace
{
    struct Result
    {
        bool found{false};
        double cost{0.0};
        std::size_t expansions{0};
    };

    /** A* from (sx, sy) to (gx, gy) over the free cells of @p map, 8-connected, no corner cutting. */
    Result astar(const avin::grid::OccupancyGrid &map, int sx, int sy, int gx, int gy,
                 const std::function<double(int, int)> &h)
    {
        const int W = map.width(), H = map.height();
        std::vector<double> g(static_cast<std::size_t>(W) * H, std::numeric_limits<double>::infinity());
        std::vector<char> closed(g.size(), 0);
        using Item = std::pair<double, int>;  // (f, cell)
        std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
        g[static_cast<std::size_t>(sy) * W + sx] = 0.0;
        open.push({h(sx, sy), sy * W + sx});
        Result r;
        while (!open.empty())
        {
            const int c = open.top().second;
            open.pop();
            if (closed[static_cast<std::size_t>(c)])
                continue;
            closed[static_cast<std::size_t>(c)] = 1;
            const int x = c % W, y = c / W;
            if (x == gx && y == gy)
            {
                r.found = true;
                r.cost = g[static_cast<std::size_t>(c)];
                return r;
            }
            ++r.expansions;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                    const int nx = x + dx, ny = y + dy;
                    if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= W || ny >= H || map.occupied(nx, ny))
                        continue;
                    if (dx != 0 && dy != 0 && (map.occupied(x + dx, y) || map.occupied(x, y + dy)))
                        continue;  // no corner cutting
                    const double ng = g[static_cast<std::size_t>(c)] + ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
                    const int n = ny * W + nx;
                    if (ng < g[static_cast<std::size_t>(n)])
                    {
                        g[static_cast<std::size_t>(n)] = ng;
                        const double hn = h(nx, ny);
                        if (std::isfinite(hn))
                            open.push({ng + hn, n});
                    }
                }
        }
        return r;
    }
}  // namespace

int main(int argc, char **argv)
{
    const std::string mapPath = argc > 1 ? argv[1] : "maps/tb3_sandbox.yaml";
    const std::string modelPath = argc > 2 ? argv[2] : "models/avin2d_grid2d_32.pt";
    try
    {
        // Finer maps are planned at 0.2 m cells (conservatively: a cell is occupied if any finer
        // cell is); coarser ones as they are.
        auto map = avin::grid::loadMapServer(mapPath);
        if (map.resolution() < 0.2)
            map = map.resampled(0.2);
        // The query in metres (tb3_sandbox's, as in benchmarks/configs/guided.cfg; pass x0 y0 x1 y1
        // after the model for another map), to cells.
        const double x0 = argc > 6 ? std::atof(argv[3]) : -1.9, y0 = argc > 6 ? std::atof(argv[4]) : 0.1;
        const double x1 = argc > 6 ? std::atof(argv[5]) : 1.9, y1 = argc > 6 ? std::atof(argv[6]) : 0.1;
        auto cell = [&](double x, double y, int &ix, int &iy) {
            ix = static_cast<int>(std::floor((x - map.originX()) / map.resolution()));
            iy = static_cast<int>(std::floor((y - map.originY()) / map.resolution()));
            return ix >= 0 && iy >= 0 && ix < map.width() && iy < map.height() && !map.occupied(ix, iy);
        };
        int sx = 0, sy = 0, gx = 0, gy = 0;
        if (!cell(x0, y0, sx, sy) || !cell(x1, y1, gx, gy))
        {
            std::fprintf(stderr, "%s: the start or goal is outside the map or on an occupied cell\n", mapPath.c_str());
            return 2;
        }

        // The network and its calibration (fitted by `avin calibrate`, bound to this model file).
        const auto model = avin::learning::Model::load(modelPath);
        const auto calibration = avin::learning::ValueCalibration::load(modelPath + ".calib.json");
        calibration.checkModel(model, modelPath + ".calib.json");
        calibration.checkModelFile(modelPath, modelPath + ".calib.json");
        avin::learning::ValueMap::Options options;
        options.maxNetworkCalls = 8;  // windows along the 2D shortest path; octile beyond them
        const avin::learning::ValueMap valueMap(model, calibration, map, {sx, sy, 0}, {gx, gy, 0}, options);
        std::printf("map %s: %dx%d cells; query (%d, %d) -> (%d, %d); value map: %d network calls, %.1f ms\n",
                    mapPath.c_str(), map.width(), map.height(), sx, sy, gx, gy, valueMap.networkCalls(),
                    1e3 * valueMap.inferenceSeconds());

        const auto octile = [&](int x, int y) {
            const double ax = std::abs(x - gx), ay = std::abs(y - gy);
            return std::max(ax, ay) + (std::sqrt(2.0) - 1.0) * std::min(ax, ay);
        };
        // costToGo is read-only and thread-safe: call it from any search, any thread.
        const auto avin = [&](int x, int y) { return valueMap.costToGo(x, y); };
        for (const auto &[name, h] : {std::make_pair(std::string("octile"), std::function<double(int, int)>(octile)),
                                      std::make_pair(std::string("AVIN value map"), std::function<double(int, int)>(avin))})
        {
            const Result r = astar(map, sx, sy, gx, gy, h);
            std::printf("%-16s %s, cost %.3f cells, %zu expansions\n", name.c_str(), r.found ? "found" : "not found",
                        r.cost, r.expansions);
        }
        return 0;
    }
    catch (const std::exception &e)
    {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
