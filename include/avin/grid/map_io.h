#pragma once
// Map file formats: ROS map_server (YAML + PGM/PNG), bare PGM/PNG images, and the MovingAI
// benchmark formats (.map grids and .scen scenario lists).
//
// Every reader treats its file as untrusted: sizes, numbers, ranges and lengths are validated
// before use, and every problem is reported as an avin::InputError whose message names the file,
// the line or field, and what is wrong. Every writer goes through avin::writeFileAtomic.
#include <string>
#include <vector>

#include "avin/grid/occupancy_grid.h"

namespace avin::grid
{
    /** Largest number of cells any reader accepts (2^28: 256 MiB of cells). */
    constexpr long long MAX_MAP_CELLS = 1LL << 28;

    /** Load a ROS map_server map: a YAML file with the keys
     *  - image (required): PGM (P5/P2, maxval 1..65535) or PNG (grey/RGB(A)); a relative path is
     *    relative to the YAML file's directory;
     *  - resolution (required): metres per cell, finite and > 0;
     *  - origin (required): [x, y, yaw], the pose of the lower-left corner of cell (0, 0); a
     *    nonzero yaw is rejected (rotated maps are not supported);
     *  - occupied_thresh, free_thresh (required): in [0, 1], free_thresh < occupied_thresh;
     *  - negate (optional, default 0): 0/1 or true/false;
     *  - mode (optional, default trinary): trinary | scale | raw.
     *  Any other key is an error.
     *
     *  Occupancy (map_server rules): a pixel's occupancy probability is p = (maxval - v) / maxval
     *  for grey value v (the mean of the colour channels for RGB; alpha is ignored), or v / maxval
     *  with negate. trinary and scale: p > occupied_thresh is occupied, p < free_thresh is free,
     *  anything in between is unknown (trinary) or an intermediate cost (scale); both are loaded
     *  as occupied, because the grid is binary and planning must be conservative.
     *  raw: the pixel value itself is the map_server occupancy value in percent (0..100; 101..255,
     *  e.g. 255 = -1, means unknown): p = v / 100 with the same thresholds, and unknown is
     *  occupied; so v >= 100 is always occupied, and with the usual thresholds v = 0 is free.
     *  negate does not apply in raw mode (as in map_server).
     *
     *  Image row 0 is the top of the map: pixel (col, row) becomes cell (col, height - 1 - row).
     *  @throws avin::InputError on any malformed, missing, oversized or unsupported input. */
    OccupancyGrid loadMapServer(const std::string &yamlPath);

    /** Write @p grid as a map_server map: @p yamlPath (mode trinary, negate 0, occupied_thresh
     *  0.65, free_thresh 0.196, origin [x, y, 0]) plus a binary PGM next to it named after the
     *  YAML file with the extension replaced by ".pgm" (free = 254, occupied = 0). Numbers are
     *  written with 17 significant digits, so loadMapServer returns an identical grid. Both files
     *  are written atomically (image first). */
    void saveMapServer(const OccupancyGrid &grid, const std::string &yamlPath);

    /** Load a PGM or PNG image (recognised by its magic bytes, not its extension) with the
     *  trinary map_server rules of loadMapServer (unknown = occupied).
     *  @throws avin::InputError on malformed input or bad parameters. */
    OccupancyGrid loadImageMap(const std::string &imagePath, double resolution, double originX, double originY,
                               double occupiedThresh = 0.65, double freeThresh = 0.196, bool negate = false);

    /** Load a MovingAI benchmark map ("type octile", "height H", "width W", "map", then H rows of
     *  W characters; the height and width lines may come in either order). Passable: '.', 'G',
     *  'S'; blocked: '@', 'O', 'T', 'W'; anything else is an error naming line and column.
     *  MovingAI rows count from the top, so MovingAI (x, y) is our cell (x, H - 1 - y).
     *  The grid has resolution 1 and origin (0, 0). */
    OccupancyGrid loadMovingAIMap(const std::string &path);

    /** Write @p grid in the MovingAI .map format ('.' free, '@' occupied), atomically.
     *  Resolution and origin are not part of the format and are not written. */
    void saveMovingAIMap(const OccupancyGrid &grid, const std::string &path);

    /** MovingAI (x, y) (y counted from the top row) of a map with @p mapHeight rows -> our cell. */
    inline void movingAIToCell(int x, int y, int mapHeight, int &ix, int &iy)
    {
        ix = x;
        iy = mapHeight - 1 - y;
    }

    /** Our cell (ix, iy) (iy counted from the bottom row) -> MovingAI (x, y). */
    inline void cellToMovingAI(int ix, int iy, int mapHeight, int &x, int &y)
    {
        x = ix;
        y = mapHeight - 1 - iy;
    }

    /** One line of a MovingAI .scen file. Coordinates are in MovingAI's convention (x = column,
     *  y = row counted from the TOP); use startCell()/goalCell() for our cells. */
    struct ScenarioEntry
    {
        int bucket{0};
        std::string map;  ///< map file name as written in the scenario (no whitespace)
        int mapWidth{0};
        int mapHeight{0};
        int startX{0};
        int startY{0};
        int goalX{0};
        int goalY{0};
        double optimalLength{0.0};  ///< octile length of an optimal path (MovingAI: diagonal = sqrt 2)

        /** Start as our cell (ix, iy), iy counted from the bottom. */
        void startCell(int &ix, int &iy) const
        {
            movingAIToCell(startX, startY, mapHeight, ix, iy);
        }
        /** Goal as our cell (ix, iy), iy counted from the bottom. */
        void goalCell(int &ix, int &iy) const
        {
            movingAIToCell(goalX, goalY, mapHeight, ix, iy);
        }
        /** Set the start from our cell (ix, iy); mapHeight must already be set. */
        void setStartCell(int ix, int iy)
        {
            cellToMovingAI(ix, iy, mapHeight, startX, startY);
        }
        /** Set the goal from our cell (ix, iy); mapHeight must already be set. */
        void setGoalCell(int ix, int iy)
        {
            cellToMovingAI(ix, iy, mapHeight, goalX, goalY);
        }

        bool operator==(const ScenarioEntry &o) const
        {
            return bucket == o.bucket && map == o.map && mapWidth == o.mapWidth && mapHeight == o.mapHeight &&
                   startX == o.startX && startY == o.startY && goalX == o.goalX && goalY == o.goalY &&
                   optimalLength == o.optimalLength;
        }
    };

    /** Load a MovingAI .scen file: first line "version 1" (or "version 1.0"), then one entry per
     *  line, 9 fields separated by tabs or spaces: bucket map width height startX startY goalX
     *  goalY optimalLength. Blank lines are skipped. Validated: field count, integers, bucket
     *  >= 0, 1 <= width/height <= OccupancyGrid::MAX_SIDE, start and goal inside width x height,
     *  optimalLength finite and >= 0. */
    std::vector<ScenarioEntry> loadMovingAIScen(const std::string &path);

    /** Write a MovingAI .scen file ("version 1", tab-separated; optimalLength with 17 significant
     *  digits so that it round-trips exactly), atomically. Entries are validated as on loading
     *  (map names must be non-empty and free of whitespace).
     *  @throws avin::InputError naming the entry if one is invalid; nothing is written then. */
    void saveMovingAIScen(const std::vector<ScenarioEntry> &entries, const std::string &path);

    /** Load a map by extension (case-insensitive): .yaml/.yml map_server, .map MovingAI,
     *  .pgm/.png an image at resolution 1 and origin (0, 0) with the default thresholds.
     *  @throws avin::InputError for any other extension. */
    OccupancyGrid loadAnyMap(const std::string &path);
}  // namespace avin::grid
