#include "avin/learning/value_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "avin/grid/error.h"
#include "avin/grid/input_file.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"

namespace avin::learning
{
    namespace
    {
        constexpr double INF = std::numeric_limits<double>::infinity();

        std::string architectureString(const Model &model)
        {
            std::string out;
            for (const auto &[k, v] : model.config().describe())
                out += (out.empty() ? "" : ";") + k + "=" + v;
            return out;
        }

        /** One (value, true cost) sample per level, gathered from start windows of a dataset. */
        struct Samples
        {
            std::vector<std::vector<std::pair<double, double>>> perLevel;
        };

        /** The window geometry of Model::ValueLevels: finest level covering window cell (wx, wy) and
         *  that level's cell; -1 when no level covers it. */
        int finestLevel(const Model::ValueLevels &v, int wx, int wy, int &col, int &row)
        {
            for (int l = 0; l < v.levels; ++l)
            {
                const int o = v.origin(l), c = v.cellSize(l);
                if (wx < o || wy < o)
                    continue;
                col = (wx - o) / c;
                row = (wy - o) / c;
                if (col < v.side && row < v.side)
                    return l;
            }
            return -1;
        }

        /** Calls @p visit(level, value, trueCost) for every free reachable cell of every task's start
         *  window (all covering levels when @p allLevels, else the finest). */
        template <class Visit>
        void forEachSample(const Model &model, const data::Dataset &ds, int maxEnvironments, bool allLevels, Visit &&visit)
        {
            if (ds.kind == data::DatasetKind::SE2)
                throw InputError("value calibration", "", "needs a 2D dataset (grid2d or maze2d), got an SE(2) one");
            const int S = model.config().mapSize, half = S / 2;
            const int nEnv = std::min<int>(static_cast<int>(ds.environments.size()), std::max(0, maxEnvironments));
            struct Item
            {
                const data::Environment *env;
                data::Pose goal;
            };
            std::vector<Item> items;
            for (int e = 0; e < nEnv; ++e)
                for (const auto &t : ds.environments[static_cast<std::size_t>(e)].tasks)
                    items.push_back({&ds.environments[static_cast<std::size_t>(e)], t.path.back()});
            constexpr int BATCH = 128;
            data::WindowBatch w;
            Model::ValueLevels values;
            const data::Environment *fieldEnv = nullptr;
            data::Pose fieldGoal{-1, -1, 0};
            std::vector<double> exact;
            std::unique_ptr<search::Grid2DEnvironment> grid;
            for (std::size_t begin = 0; begin < items.size(); begin += BATCH)
            {
                const std::size_t end = std::min(items.size(), begin + BATCH);
                w.resize(S, static_cast<int>(end - begin));
                for (std::size_t i = begin; i < end; ++i)
                    data::fillWindow(items[i].env->map, items[i].env->start, items[i].goal, false, w,
                                     static_cast<int>(i - begin));
                model.values(w, values);
                for (std::size_t i = begin; i < end; ++i)
                {
                    const Item &it = items[i];
                    if (fieldEnv != it.env)
                    {
                        grid = std::make_unique<search::Grid2DEnvironment>(it.env->map);
                        fieldEnv = it.env;
                        fieldGoal = {-1, -1, 0};
                    }
                    if (!(fieldGoal == it.goal))
                    {
                        exact = search::costToGoField2D(*grid, it.goal.x, it.goal.y);
                        fieldGoal = it.goal;
                    }
                    const int b = static_cast<int>(i - begin);
                    const int x0 = it.env->start.x - half, y0 = it.env->start.y - half;
                    const auto &map = it.env->map;
                    for (int wy = 0; wy < S; ++wy)
                        for (int wx = 0; wx < S; ++wx)
                        {
                            const int x = x0 + wx, y = y0 + wy;
                            if (x < 0 || y < 0 || x >= map.width() || y >= map.height())
                                continue;
                            const double c = exact[static_cast<std::size_t>(y) * map.width() + x];
                            if (!std::isfinite(c))
                                continue;
                            int col = 0, row = 0;
                            const int finest = finestLevel(values, wx, wy, col, row);
                            if (finest < 0)
                                continue;
                            if (!allLevels)
                            {
                                visit(finest, values.at(b, finest, row, col), c);
                                continue;
                            }
                            for (int l = finest; l < values.levels; ++l)
                            {
                                const int o = values.origin(l), cs = values.cellSize(l);
                                visit(l, values.at(b, l, (wy - o) / cs, (wx - o) / cs), c);
                            }
                        }
                }
            }
        }

        /** Weighted pool-adjacent-violators: the best non-increasing (or, with @p increasing,
         *  non-decreasing) fit of y over x, in place. Returns the weighted squared error of the fit. */
        double poolMonotone(std::vector<double> &y, std::vector<double> &weight, std::vector<double> &x, bool increasing)
        {
            const std::vector<double> y0 = y, w0 = weight;
            if (increasing)
                for (auto &v : y)
                    v = -v;
            struct Block
            {
                double sumWY, sumW, sumWX;
            };
            std::vector<Block> blocks;
            for (std::size_t i = 0; i < y.size(); ++i)
            {
                blocks.push_back({weight[i] * y[i], weight[i], weight[i] * x[i]});
                // non-increasing: merge while the last block is above its predecessor
                while (blocks.size() >= 2)
                {
                    const Block &a = blocks[blocks.size() - 2], &b = blocks.back();
                    if (a.sumWY / a.sumW >= b.sumWY / b.sumW)
                        break;
                    const Block merged{a.sumWY + b.sumWY, a.sumW + b.sumW, a.sumWX + b.sumWX};
                    blocks.pop_back();
                    blocks.back() = merged;
                }
            }
            double sse = 0;
            std::size_t i = 0;
            for (const auto &b : blocks)
            {
                const double mean = b.sumWY / b.sumW;
                for (double covered = 0; covered < b.sumW - 1e-9 && i < y0.size(); ++i)
                {
                    const double fitted = increasing ? -mean : mean;
                    sse += w0[i] * (y0[i] - fitted) * (y0[i] - fitted);
                    covered += w0[i];
                }
            }
            y.clear();
            weight.clear();
            x.clear();
            for (const auto &b : blocks)
            {
                y.push_back(increasing ? -b.sumWY / b.sumW : b.sumWY / b.sumW);
                weight.push_back(b.sumW);
                x.push_back(b.sumWX / b.sumW);
            }
            return sse;
        }

    }  // namespace

    // ------------------------------------------------------------------ ValueCalibration --
    ValueCalibration ValueCalibration::fit(const Model &model, const data::Dataset &ds, int maxEnvironments, int bins)
    {
        if (bins < 2 || bins > 10000)
            throw InputError("value calibration", "bins", "must be in 2..10000, got " + std::to_string(bins));
        std::vector<std::vector<std::pair<double, double>>> perLevel;
        forEachSample(model, ds, maxEnvironments, true, [&](int level, double v, double c) {
            if (perLevel.size() <= static_cast<std::size_t>(level))
                perLevel.resize(static_cast<std::size_t>(level) + 1);
            perLevel[static_cast<std::size_t>(level)].emplace_back(v, c);
        });
        if (perLevel.empty())
            throw InputError("value calibration", "", "the dataset gave no samples");
        ValueCalibration cal;
        cal.architecture_ = architectureString(model);
        for (std::size_t l = 0; l < perLevel.size(); ++l)
        {
            auto &p = perLevel[l];
            if (p.size() < static_cast<std::size_t>(bins))
                throw InputError("value calibration", "level " + std::to_string(l + 1), "too few samples to fit");
            std::sort(p.begin(), p.end());
            std::vector<double> x, y, w;
            for (int b = 0; b < bins; ++b)
            {
                const std::size_t lo = p.size() * static_cast<std::size_t>(b) / static_cast<std::size_t>(bins);
                const std::size_t hi = p.size() * static_cast<std::size_t>(b + 1) / static_cast<std::size_t>(bins);
                double sv = 0, sc = 0;
                for (std::size_t i = lo; i < hi; ++i)
                {
                    sv += p[i].first;
                    sc += p[i].second;
                }
                const double n = static_cast<double>(hi - lo);
                x.push_back(sv / n);
                y.push_back(sc / n);
                w.push_back(n);
            }
            // The sign of a learned value is free (the policy layer can flip it): fit both
            // directions and keep the better one.
            std::vector<double> yUp = y, wUp = w, xUp = x;
            const double sseDown = poolMonotone(y, w, x, false);
            const double sseUp = poolMonotone(yUp, wUp, xUp, true);
            if (sseUp < sseDown)
            {
                y = std::move(yUp);
                w = std::move(wUp);
                x = std::move(xUp);
            }
            Curve c;
            for (std::size_t i = 0; i < x.size(); ++i)
            {
                if (!c.value.empty() && !(x[i] > c.value.back()))
                    continue;  // equal values (a constant region of the field): keep the first
                c.value.push_back(x[i]);
                c.cost.push_back(std::max(0.0, y[i]));
            }
            cal.curves_.push_back(std::move(c));
        }
        cal.fitStats_ = cal.evaluate(model, ds, maxEnvironments);
        return cal;
    }

    ValueCalibration::FitStats ValueCalibration::evaluate(const Model &model, const data::Dataset &ds,
                                                          int maxEnvironments) const
    {
        checkModel(model, "value calibration");
        FitStats s;
        double sq = 0, rel = 0, bias = 0;
        std::size_t relN = 0;
        forEachSample(model, ds, maxEnvironments, false, [&](int level, double v, double c) {
            const double e = apply(level, v);
            sq += (e - c) * (e - c);
            bias += e - c;
            if (c >= 1.0)
            {
                rel += std::abs(e - c) / c;
                ++relN;
            }
            ++s.samples;
        });
        if (s.samples > 0)
        {
            s.rmse = std::sqrt(sq / static_cast<double>(s.samples));
            s.meanBias = bias / static_cast<double>(s.samples);
        }
        s.meanAbsRelError = relN > 0 ? rel / static_cast<double>(relN) : 0.0;
        return s;
    }

    void ValueCalibration::checkModel(const Model &model, const std::string &source) const
    {
        const std::string arch = architectureString(model);
        if (arch != architecture_)
            throw InputError(source, "architecture", "the calibration was fitted for \"" + architecture_ +
                                                         "\", the model is \"" + arch + "\"");
        const int levels = model.config().arch == NetworkConfig::Arch::AVIN2D ? model.config().levels : 1;
        if (levels != this->levels())
            throw InputError(source, "levels", "the model has " + std::to_string(levels) + " value levels, the calibration " +
                                                   std::to_string(this->levels()));
    }

    // -------------------------------------------------------------------------- ValueMap --
    ValueMap::ValueMap(const Model &model, const ValueCalibration &calibration, const grid::OccupancyGrid &map,
                       const data::Pose &start, const data::Pose &goal, const Options &options)
      : width_(map.width()), height_(map.height())
    {
        calibration.checkModel(model, "value map calibration");
        if (options.maxNetworkCalls < 1 || options.maxNetworkCalls > 4096)
            throw InputError("value map", "max_network_calls",
                             "must be in 1..4096, got " + std::to_string(options.maxNetworkCalls));
        auto checkCell = [&](const data::Pose &p, const char *what) {
            if (p.x < 0 || p.y < 0 || p.x >= width_ || p.y >= height_)
                throw QueryError(std::string("value map: the ") + what + " cell (" + std::to_string(p.x) + ", " +
                                 std::to_string(p.y) + ") is outside the " + std::to_string(width_) + " x " +
                                 std::to_string(height_) + " map");
            if (map.occupied(p.x, p.y))
                throw QueryError(std::string("value map: the ") + what + " cell (" + std::to_string(p.x) + ", " +
                                 std::to_string(p.y) + ") is occupied");
        };
        checkCell(start, "start");
        checkCell(goal, "goal");

        const search::Grid2DEnvironment env(map);
        const std::vector<double> exact = search::costToGoField2D(env, goal.x, goal.y);
        const int S = model.config().mapSize, half = S / 2;
        const auto W = static_cast<std::size_t>(width_);
        auto at = [&](int x, int y) { return exact[static_cast<std::size_t>(y) * W + static_cast<std::size_t>(x)]; };

        // Tile centres: the start, then every S/2 cells along the steepest descent of the exact field.
        std::vector<data::Pose> centres{start};
        {
            data::Pose p = start;
            int steps = 0;
            while (static_cast<int>(centres.size()) < options.maxNetworkCalls && !(p == goal) && std::isfinite(at(p.x, p.y)))
            {
                data::Pose best = p;
                double bestCost = at(p.x, p.y);
                for (int a = 0; a < 8; ++a)
                {
                    const int nx = p.x + search::MOVE_DX[a], ny = p.y + search::MOVE_DY[a];
                    if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_ || !std::isfinite(at(nx, ny)))
                        continue;
                    if (at(nx, ny) < bestCost)
                    {
                        bestCost = at(nx, ny);
                        best = {nx, ny, 0};
                    }
                }
                if (best == p)
                    break;
                p = best;
                if (++steps % half == 0)
                    centres.push_back(p);
            }
        }

        // Subgoal per tile: the goal when inside the window, else the in-window cell closest to it.
        data::WindowBatch batch;
        batch.resize(S, static_cast<int>(centres.size()));
        std::vector<double> offset(centres.size(), 0.0);
        for (std::size_t t = 0; t < centres.size(); ++t)
        {
            const data::Pose &c = centres[t];
            const int x0 = c.x - half, y0 = c.y - half;
            data::Pose sub = goal;
            if (goal.x < x0 || goal.y < y0 || goal.x >= x0 + S || goal.y >= y0 + S)
            {
                double best = INF;
                for (int y = std::max(0, y0); y < std::min(height_, y0 + S); ++y)
                    for (int x = std::max(0, x0); x < std::min(width_, x0 + S); ++x)
                        if (at(x, y) < best)
                        {
                            best = at(x, y);
                            sub = {x, y, 0};
                        }
                offset[t] = std::isfinite(best) ? best : 0.0;
            }
            data::fillWindow(map, c, sub, false, batch, static_cast<int>(t));
        }
        Model::ValueLevels values;
        const auto t0 = std::chrono::steady_clock::now();
        model.values(batch, values);
        inferenceSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        networkCalls_ = static_cast<int>(centres.size());

        // Each cell: the nearest tile (Chebyshev distance to its centre), its finest covering level.
        field_.assign(W * static_cast<std::size_t>(height_), INF);
        coverage_.assign(field_.size(), 0);
        std::vector<int> nearest(field_.size(), std::numeric_limits<int>::max());
        for (std::size_t t = 0; t < centres.size(); ++t)
        {
            const data::Pose &c = centres[t];
            const int x0 = c.x - half, y0 = c.y - half;
            for (int wy = 0; wy < S; ++wy)
                for (int wx = 0; wx < S; ++wx)
                {
                    const int x = x0 + wx, y = y0 + wy;
                    if (x < 0 || y < 0 || x >= width_ || y >= height_ || !std::isfinite(at(x, y)))
                        continue;
                    const std::size_t i = static_cast<std::size_t>(y) * W + static_cast<std::size_t>(x);
                    const int d = std::max(std::abs(x - c.x), std::abs(y - c.y));
                    if (d >= nearest[i])
                        continue;
                    int col = 0, row = 0;
                    const int level = finestLevel(values, wx, wy, col, row);
                    if (level < 0)
                        continue;
                    nearest[i] = d;
                    field_[i] = calibration.apply(level, values.at(static_cast<int>(t), level, row, col)) + offset[t];
                    coverage_[i] = 1;
                }
        }
        for (int y = 0; y < height_; ++y)
            for (int x = 0; x < width_; ++x)
            {
                const std::size_t i = static_cast<std::size_t>(y) * W + static_cast<std::size_t>(x);
                if (!coverage_[i] && std::isfinite(at(x, y)))
                    field_[i] = search::octileDistance(x - goal.x, y - goal.y);
            }
        field_[static_cast<std::size_t>(goal.y) * W + static_cast<std::size_t>(goal.x)] = 0.0;
    }
}  // namespace avin::learning
