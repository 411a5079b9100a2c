#pragma once
// Generated SE(2) worlds for the hard-problem benchmark (benchmarks/configs/hard.cfg): large maps of
// rooms and doorways, maze corridors and cluttered fields, each with one far query, all fixed by a
// seed. Internal to the benchmark runner.
#include <cstdint>
#include <string>

#include "avin/grid/occupancy_grid.h"
#include "avin/ompl/lattice_frame.h"
#include "avin/search/se2_lattice.h"

namespace avin::planning::detail
{
    /** World @p index of a set (@p kind as isHardWorldKind accepts; its own seed derived from
     *  @p seed), in cells (resolution 1). */
    grid::OccupancyGrid generateHardWorld(const std::string &kind, int size, std::uint64_t seed, int index);

    /** A far query on @p env: start and goal are random valid poses at least half the map's side
     *  apart (octile distance), the goal is reachable on the lattice, and A* with footprint2d_turn
     *  expands at least @p minExpansions states for it (the hard problems). Drawn from @p seed; false
     *  when MAX_QUERY_DRAWS draws find none. */
    bool pickFarQuery(const search::SE2LatticeEnvironment &env, std::uint64_t seed, LatticePose &start,
                      LatticePose &goal, long long minExpansions = 0);
    constexpr int MAX_QUERY_DRAWS = 50;
}  // namespace avin::planning::detail
