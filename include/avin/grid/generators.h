#pragma once
// Seeded, reproducible world generators: the same seed gives the same map, byte for byte.
#include <cstdint>

#include "avin/grid/occupancy_grid.h"

namespace avin::grid
{
    /** Random axis-aligned rectangles, placed uniformly (overlaps allowed, clipped at the border).
     *
     *  The VIN/AVIN grid-world distribution: the authors' generator draws 284..575 rectangles of side
     *  1..(3S/32 - 1) over a 2S x 2S map; our worlds are the S x S map itself, so the count is scaled
     *  by area to 71..143 and sides stay 1..(3S/32 - 1) (at least 1). Density inside the map is about
     *  0.2 at S = 32 (the authors measured 0.206 inside their planning window). The SE(2) variant is
     *  the authors' sparser setting: 24..83 rectangles of side 1..(5S/32 - 1) over 2S x 2S, i.e. 6..20
     *  over S x S (density about 0.065). */
    struct RandomRectanglesParams
    {
        int minObstacles{71};   ///< inclusive
        int maxObstacles{144};  ///< exclusive
        int minSide{1};         ///< inclusive
        int maxSide{3};         ///< exclusive
        /** The paper's 2D grid worlds for an S x S map. */
        static RandomRectanglesParams gridWorld(int size);
        /** The authors' sparser SE(2) ("3D") worlds for an S x S map. */
        static RandomRectanglesParams se2World(int size);
    };

    OccupancyGrid generateRandomRectangles(int size, const RandomRectanglesParams &params, std::uint64_t seed);

    /** A perfect maze (exactly one path between any two corridor cells; iterative depth-first carving).
     *  Corridors are @p corridorWidth cells wide, walls 1 cell thick; the lattice of corridor cells is
     *  aligned so that the map centre (size/2, size/2) lies in a corridor. Cells outside the maze lattice
     *  are walls. */
    OccupancyGrid generateMaze(int size, int corridorWidth, std::uint64_t seed);

    /** Rooms and doorways: a building of rectangular rooms (sides of 24..47 cells, walls 2 cells
     *  thick), with doorways of 5..8 cells joining every room to the rest (a random spanning tree, plus
     *  a door in about one wall in five besides), and 0..3 random blocks of furniture (2..8 cells a
     *  side) in each room, none in front of a doorway. For the Centauro footprint at 0.2 m cells (wheels
     *  2 cells out along each axis, 2.83 on the diagonals) a 5- or 6-cell door passes only at the
     *  axis-aligned headings, a 7- or 8-cell one at every heading. Borders are walls. */
    OccupancyGrid generateRooms(int size, std::uint64_t seed);

    /** A cluttered field: about size^2 / 120 random rectangles of side 1..6 (density ~0.12), then a
     *  free border strip of 3 cells, so that a robot can go round the field. */
    OccupancyGrid generateClutter(int size, std::uint64_t seed);
}  // namespace avin::grid
