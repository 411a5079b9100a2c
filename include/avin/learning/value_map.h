#pragma once
// ValueMap: the AVIN value field of one map and goal as a cost-to-go estimate, behind a Torch-free
// interface, for use as a heuristic in one's own searches (avin::search::AStar, FocalSearch, OMPL's
// ValueMapObjective).
//
// What it does, per query (map, start, goal):
//  1. Runs the network a bounded number of times (default once), each on the robot-centred window of
//     a tile centre: the start, then (with more calls) points every S/2 cells along the exact 2D
//     shortest path to the goal, so long queries on large maps are covered along the corridor that
//     matters. All calls go in one batch.
//  2. Goals outside a tile's window are replaced by a subgoal: the in-window free cell with the least
//     exact 2D cost-to-go to the goal; the tile then estimates cost-to-subgoal + that cost-to-go.
//  3. Turns the network's values into cells of cost-to-go with a calibration fitted on training data
//     (ValueCalibration): per level of abstraction, a monotone piecewise-linear map
//     from value to cost (the sign of a learned value is free: the direction is fitted too), by
//     binning and pool-adjacent-violators (isotonic regression).
//  4. A cell gets the estimate of the finest level that covers it in the tile nearest to it;
//     cells outside every tile get the admissible octile distance (and blocked or unreachable cells
//     infinity, as the exact 2D cost-to-go says).
//
// The estimate is NOT admissible (it is a learned mean): use it as a focal / inadmissible heuristic,
// or max it with an admissible one only where admissibility does not matter. Units: cells of the
// map (multiply by the resolution for metres). Read-only and thread-safe after construction.
#include <cstdint>
#include <string>
#include <vector>

#include "avin/data/dataset.h"
#include "avin/grid/occupancy_grid.h"
#include "avin/learning/model.h"

namespace avin::learning
{
    /** Value -> cost-to-go (cells) per level of a model, fitted on a dataset. */
    class ValueCalibration
    {
    public:
        struct Curve
        {
            std::vector<double> value;  ///< knots, strictly increasing
            std::vector<double> cost;   ///< cost at each knot, monotone, finite, >= 0
        };
        struct FitStats
        {
            std::size_t samples{0};
            double rmse{0};              ///< cells, over all (cell, goal) samples
            double meanAbsRelError{0};   ///< mean |estimate - true| / true over samples with true >= 1
            double meanBias{0};          ///< mean (estimate - true), cells
        };

        /** Fits one curve per level of @p model on up to @p maxEnvironments environments of a 2D
         *  dataset: every free, reachable cell of every level of the start window, against the exact
         *  2D cost-to-go to each task's goal. */
        static ValueCalibration fit(const Model &model, const data::Dataset &dataset, int maxEnvironments = 500,
                                    int bins = 48);
        /** The fit's error on another dataset (e.g. validation), computed the same way. */
        FitStats evaluate(const Model &model, const data::Dataset &dataset, int maxEnvironments = 200) const;

        /** Cost-to-go [cells] for value @p v at level @p level (clamped to the end knots). */
        double apply(int level, double v) const;
        int levels() const
        {
            return static_cast<int>(curves_.size());
        }
        const Curve &curve(int level) const
        {
            return curves_.at(static_cast<std::size_t>(level));
        }
        /** What the model card of the fitted model says it is (checked on use). */
        const std::string &architecture() const
        {
            return architecture_;
        }
        const FitStats &fitStats() const
        {
            return fitStats_;
        }

        /** FNV-1a 64 digest (hex) of the model file the calibration was fitted for ("" = unknown). A
         *  calibration belongs to one set of weights: checkModelFile() refuses another file. */
        const std::string &modelDigest() const
        {
            return modelDigest_;
        }
        void setModelDigest(const std::string &digest)
        {
            modelDigest_ = digest;
        }
        /** Throws avin::InputError naming both files when the digests differ (no-op when unknown). */
        void checkModelFile(const std::string &modelPath, const std::string &source) const;
        /** FNV-1a 64 of a file's bytes, as 16 hex digits; throws avin::InputError if unreadable. */
        static std::string fileDigest(const std::string &path);

        /** JSON (format "avin-value-calibration-1"), written atomically. */
        void save(const std::string &path) const;
        /** Throws avin::InputError naming @p path for missing, malformed or inconsistent files. */
        static ValueCalibration load(const std::string &path);
        /** Parses the JSON text (@p source names it in errors). */
        static ValueCalibration parse(const std::string &text, const std::string &source);
        /** Throws avin::InputError (naming @p source) unless it fits @p model: same level count and
         *  architecture. */
        void checkModel(const Model &model, const std::string &source) const;

    private:
        std::vector<Curve> curves_;
        std::string architecture_;
        std::string modelDigest_;
        FitStats fitStats_;
    };

    class ValueMap
    {
    public:
        struct Options
        {
            /// Network calls per query (tiles), >= 1.
            int maxNetworkCalls{1};
        };

        /** Runs the network (Options::maxNetworkCalls tiles, one batch) for @p map, @p start, @p goal.
         *  Throws avin::QueryError when start or goal is out of bounds or blocked, avin::InputError
         *  when the calibration does not fit the model. */
        ValueMap(const Model &model, const ValueCalibration &calibration, const grid::OccupancyGrid &map,
                 const data::Pose &start, const data::Pose &goal, const Options &options);
        ValueMap(const Model &model, const ValueCalibration &calibration, const grid::OccupancyGrid &map,
                 const data::Pose &start, const data::Pose &goal)
          : ValueMap(model, calibration, map, start, goal, Options{})
        {
        }

        /** Estimated cost-to-go [cells] from cell (x, y); infinity for blocked or unreachable cells. */
        double costToGo(int x, int y) const
        {
            return field_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)];
        }
        /** True where a network estimate (not the octile fallback) answers. */
        bool covered(int x, int y) const
        {
            return coverage_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)] != 0;
        }
        /** Row-major field (width x height), for rendering. */
        const std::vector<double> &field() const
        {
            return field_;
        }
        int width() const
        {
            return width_;
        }
        int height() const
        {
            return height_;
        }
        int networkCalls() const
        {
            return networkCalls_;
        }
        /** Seconds in the network forward pass. */
        double inferenceSeconds() const
        {
            return inferenceSeconds_;
        }

    private:
        int width_{0}, height_{0};
        std::vector<double> field_;
        std::vector<std::uint8_t> coverage_;
        int networkCalls_{0};
        double inferenceSeconds_{0};
    };

    /** An avin::search heuristic over a Grid2DEnvironment-style state id (y * width + x). */
    struct ValueMapHeuristic2D
    {
        const ValueMap *map;
        double operator()(int s) const
        {
            return map->costToGo(s % map->width(), s / map->width());
        }
    };
}  // namespace avin::learning
