#pragma once
// Expert datasets: environments, planning tasks and optimal expert paths (the paper's protocol).
//
// Each environment is an S x S world; the robot starts at the centre (S/2, S/2) (and, for SE(2), a
// random heading); each task has a random reachable goal and an optimal expert path from Dijkstra.
// See docs/DATASETS.md for the binary file format.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avin/grid/footprint.h"
#include "avin/grid/occupancy_grid.h"
#include "avin/search/se2_lattice.h"

namespace avin::data
{
    enum class DatasetKind : std::uint8_t
    {
        Grid2D = 1,  ///< 2D random rectangular obstacles (the VIN/AVIN grid worlds)
        Maze2D = 2,  ///< 2D perfect mazes
        SE2 = 3,     ///< SE(2) footprint worlds (sparser rectangles), Centauro lattice
    };
    const char *kindName(DatasetKind k);
    /** grid2d | maze2d | se2; throws avin::InputError for anything else. */
    DatasetKind parseKind(const std::string &name);

    struct Pose
    {
        int x{0};
        int y{0};
        int h{0};  ///< heading index (always 0 in 2D)
        bool operator==(const Pose &o) const
        {
            return x == o.x && y == o.y && h == o.h;
        }
        bool operator!=(const Pose &o) const
        {
            return !(*this == o);
        }
    };

    struct Task
    {
        Pose goal;
        std::vector<Pose> path;  ///< expert optimal path, start first, goal last
        double cost{0.0};        ///< its cost in cells (turns at the lattice's turn cost)
    };

    struct Environment
    {
        grid::OccupancyGrid map;
        Pose start;
        std::vector<Task> tasks;
    };

    struct Dataset
    {
        DatasetKind kind{DatasetKind::Grid2D};
        int size{32};
        int numHeadings{1};       ///< 16 for SE(2)
        double resolution{1.0};   ///< metres per cell (0.2 for SE(2))
        std::uint64_t seed{0};
        std::string footprint;    ///< footprint name for SE(2) ("" in 2D)
        /** 2D: a diagonal move may pass between two blocked orthogonal neighbours (the authors'
            expert allows it; ours does not by default). Experts, rollouts and evaluation follow it. */
        bool cornerCutting{false};
        std::vector<Environment> environments;
        /** FNV-1a 64 of the file's body, as stored in its last 8 bytes: set by loadDataset (0 for a
            set built in memory). Names the data a model was trained on (cards, checkpoints). */
        std::uint64_t checksum{0};

        std::size_t numTasks() const;
        /** Kind, size, move rule, seed, environments and checksum in one line: two sets with the same
            identity hold the same data. */
        std::string identity() const;
    };

    struct GenerateOptions
    {
        DatasetKind kind{DatasetKind::Grid2D};
        int size{32};
        int numEnvironments{100};
        int tasksPerEnvironment{7};
        std::uint64_t seed{1};
        int threads{0};          ///< 0 = all hardware threads
        int corridorWidth{1};    ///< mazes
        bool cornerCutting{false};  ///< 2D: see Dataset::cornerCutting (refused for SE(2))
        double resolution{0.2};  ///< SE(2): metres per cell
        grid::Footprint footprint{grid::Footprint::centauro()};
        /** Called from the calling thread with (environments done, total). */
        std::function<void(int, int)> progress;
        /** generateDataset refuses, before any work, a set whose estimated memory
            (estimateDatasetBytes) exceeds this; the default is 4 GiB. */
        std::uint64_t memoryLimitBytes{std::uint64_t(4) << 30};
    };

    /** Memory a generated set will hold: its maps and its expert paths (paths taken as twice the map
        side, a generous average for these worlds), per environment. An estimate for refusing absurd
        requests up front, not an accounting. */
    std::uint64_t estimateDatasetBytes(const GenerateOptions &options);

    /** Throws avin::InputError for options generateDataset would refuse (size, counts, move rule,
        the memory estimate against memoryLimitBytes), before any work. */
    void validateGenerateOptions(const GenerateOptions &options);

    /** Deterministic for a seed, whatever the thread count. */
    Dataset generateDataset(const GenerateOptions &options);

    /** Generates environment @p index of a dataset (what generateDataset runs in parallel). */
    Environment generateEnvironment(const GenerateOptions &options, int index);
    /** The same with the SE(2) lattice geometry built once by the caller (rasterising the footprint
     *  costs about a third of an SE(2) environment); @p geometry must match options.footprint and
     *  options.resolution with 16 headings, and is ignored for the 2D kinds. */
    Environment generateEnvironment(const GenerateOptions &options, int index,
                                    const std::shared_ptr<const search::SE2LatticeGeometry> &geometry);

    /** Binary format v1 (little-endian, FNV-1a 64 checksum). Written atomically. */
    void saveDataset(const Dataset &ds, const std::string &path);
    /** Rejects truncated, corrupted, foreign or inconsistent files with avin::InputError naming the file. */
    Dataset loadDataset(const std::string &path);

    /** FNV-1a 64 of @p n bytes: the checksum a .avds file stores in its last 8 bytes (over all before). */
    std::uint64_t datasetChecksum(const char *bytes, std::size_t n);

    /** Action index of each step of a path: 2D moves 0..7, SE(2) moves 0..7 and turns 8 (-1) / 9 (+1).
     *  Throws avin::InputError if two consecutive poses are not one action apart. */
    std::vector<int> pathActions(const std::vector<Pose> &path, DatasetKind kind, int numHeadings);
    /** Sum of action costs in cells (turns at @p turnCost). */
    double pathCost(const std::vector<Pose> &path, DatasetKind kind, int numHeadings, double turnCost);
}  // namespace avin::data
