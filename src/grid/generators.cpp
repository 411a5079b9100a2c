#include "avin/grid/generators.h"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include "avin/grid/error.h"
#include "avin/grid/random.h"

namespace avin::grid
{
    RandomRectanglesParams RandomRectanglesParams::gridWorld(int size)
    {
        RandomRectanglesParams p;
        p.minObstacles = 71;
        p.maxObstacles = 144;
        p.minSide = 1;
        p.maxSide = std::max(2, 3 * size / 32);
        return p;
    }

    RandomRectanglesParams RandomRectanglesParams::se2World(int size)
    {
        RandomRectanglesParams p;
        p.minObstacles = 6;
        p.maxObstacles = 21;
        p.minSide = 1;
        p.maxSide = std::max(2, 5 * size / 32);
        return p;
    }

    OccupancyGrid generateRandomRectangles(int size, const RandomRectanglesParams &p, std::uint64_t seed)
    {
        if (size < 4 || size > OccupancyGrid::MAX_SIDE)
            throw InputError("generateRandomRectangles: size " + std::to_string(size) + " outside 4..65536");
        if (p.minObstacles < 0 || p.maxObstacles <= p.minObstacles || p.minSide < 1 || p.maxSide <= p.minSide)
            throw InputError("generateRandomRectangles: need 0 <= minObstacles < maxObstacles and 1 <= minSide < maxSide");
        Rng rng(seed);
        OccupancyGrid g(size, size);
        const auto count = rng.uniformInt(p.minObstacles, p.maxObstacles);
        for (std::int64_t i = 0; i < count; ++i)
        {
            const int x = static_cast<int>(rng.uniformInt(0, size));
            const int y = static_cast<int>(rng.uniformInt(0, size));
            const int w = static_cast<int>(rng.uniformInt(p.minSide, p.maxSide));
            const int h = static_cast<int>(rng.uniformInt(p.minSide, p.maxSide));
            for (int iy = y; iy < std::min(size, y + h); ++iy)
                for (int ix = x; ix < std::min(size, x + w); ++ix)
                    g.set(ix, iy, true);
        }
        return g;
    }

    OccupancyGrid generateMaze(int size, int corridorWidth, std::uint64_t seed)
    {
        if (corridorWidth < 1 || size < 2 * corridorWidth + 1 || size > OccupancyGrid::MAX_SIDE)
            throw InputError("generateMaze: size " + std::to_string(size) + " too small for corridor width " +
                             std::to_string(corridorWidth));
        const int pitch = corridorWidth + 1;
        // Offset of the corridor lattice so that the centre cell lies inside a corridor cell.
        const int offset = (size / 2) % pitch;
        const int n = (size - offset + 1) / pitch;  // corridor cells per side (the last wall may be the border)
        OccupancyGrid g(size, size, 1.0, 0.0, 0.0, OccupancyGrid::OCCUPIED);
        auto carve = [&](int x0, int y0, int w, int h) {
            for (int y = y0; y < std::min(size, y0 + h); ++y)
                for (int x = x0; x < std::min(size, x0 + w); ++x)
                    g.set(x, y, false);
        };
        Rng rng(seed);
        std::vector<char> visited(static_cast<std::size_t>(n) * n, 0);
        std::vector<std::pair<int, int>> stack;
        // Start the carving at the cell containing the centre, so its tree is rooted where the robot starts.
        const int c0 = std::min(n - 1, (size / 2 - offset) / pitch);
        stack.emplace_back(c0, c0);
        visited[static_cast<std::size_t>(c0) * n + c0] = 1;
        carve(offset + c0 * pitch, offset + c0 * pitch, corridorWidth, corridorWidth);
        const int dirs[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
        while (!stack.empty())
        {
            const auto [cx, cy] = stack.back();
            int options[4];
            int k = 0;
            for (int d = 0; d < 4; ++d)
            {
                const int nx = cx + dirs[d][0], ny = cy + dirs[d][1];
                if (nx >= 0 && ny >= 0 && nx < n && ny < n && !visited[static_cast<std::size_t>(ny) * n + nx])
                    options[k++] = d;
            }
            if (k == 0)
            {
                stack.pop_back();
                continue;
            }
            const int d = options[rng.uniformInt(0, k)];
            const int nx = cx + dirs[d][0], ny = cy + dirs[d][1];
            visited[static_cast<std::size_t>(ny) * n + nx] = 1;
            const int ax = offset + std::min(cx, nx) * pitch, ay = offset + std::min(cy, ny) * pitch;
            // Carve both cells and the wall between them.
            if (dirs[d][0] != 0)
                carve(ax, ay, 2 * corridorWidth + 1, corridorWidth);
            else
                carve(ax, ay, corridorWidth, 2 * corridorWidth + 1);
            stack.emplace_back(nx, ny);
        }
        return g;
    }

    namespace
    {
        /** Splits [0, size) into walls and spans: wall (2 cells), span, wall, span, ..., wall; the spans
         *  are 24..47 cells, the last one takes what is left (at least 24 when there is room for one). */
        std::vector<std::pair<int, int>> roomSpans(int size, Rng &rng)
        {
            constexpr int WALL = 2, MIN_SPAN = 24, MAX_SPAN = 48;
            std::vector<std::pair<int, int>> spans;  // [begin, end) of each room's interior
            int at = WALL;
            while (size - WALL - at >= MIN_SPAN)
            {
                int span = static_cast<int>(rng.uniformInt(MIN_SPAN, MAX_SPAN));
                if (size - WALL - (at + span + WALL) < MIN_SPAN)
                    span = size - WALL - at;  // the rest: no room for another one after it
                spans.emplace_back(at, at + span);
                at += span + WALL;
            }
            return spans;
        }
    }  // namespace

    OccupancyGrid generateRooms(int size, std::uint64_t seed)
    {
        if (size < 28 || size > 4096)
            throw InputError("generateRooms: size " + std::to_string(size) + " outside 28..4096");
        Rng rng(seed);
        const auto xs = roomSpans(size, rng), ys = roomSpans(size, rng);
        const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
        OccupancyGrid g(size, size, 1.0, 0.0, 0.0, OccupancyGrid::OCCUPIED);
        auto fill = [&g](int x0, int y0, int x1, int y1, bool occupied) {
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x)
                    g.set(x, y, occupied);
        };
        for (const auto &[y0, y1] : ys)
            for (const auto &[x0, x1] : xs)
                fill(x0, y0, x1, y1, false);
        // Doors: a random spanning tree of the room grid (randomised Prim over the walls), then extra
        // doors in about one of five of the remaining walls. A door is a gap in the 2-cell wall.
        struct Wall
        {
            int room, other;  // room indices iy * nx + ix
            bool vertical;    // between horizontally adjacent rooms
        };
        std::vector<Wall> walls;
        for (int iy = 0; iy < ny; ++iy)
            for (int ix = 0; ix < nx; ++ix)
            {
                if (ix + 1 < nx)
                    walls.push_back({iy * nx + ix, iy * nx + ix + 1, true});
                if (iy + 1 < ny)
                    walls.push_back({iy * nx + ix, (iy + 1) * nx + ix, false});
            }
        std::vector<int> component(static_cast<std::size_t>(nx * ny));
        for (std::size_t i = 0; i < component.size(); ++i)
            component[i] = static_cast<int>(i);
        auto root = [&component](int i) {
            while (component[static_cast<std::size_t>(i)] != i)
                i = component[static_cast<std::size_t>(i)] = component[static_cast<std::size_t>(component[static_cast<std::size_t>(i)])];
            return i;
        };
        for (std::size_t i = walls.size(); i > 1; --i)  // Fisher-Yates
            std::swap(walls[i - 1], walls[static_cast<std::size_t>(rng.uniformInt(0, static_cast<std::int64_t>(i)))]);
        std::vector<std::array<int, 4>> doors;  // x0, y0, x1, y1 of each gap, to keep furniture away
        for (const Wall &w : walls)
        {
            const bool tree = root(w.room) != root(w.other);
            if (!tree && rng.uniformInt(0, 5) != 0)
                continue;
            component[static_cast<std::size_t>(root(w.room))] = root(w.other);
            const int ix = w.room % nx, iy = w.room / nx;
            const int width = static_cast<int>(rng.uniformInt(5, 9));
            if (w.vertical)
            {
                const auto [y0, y1] = ys[static_cast<std::size_t>(iy)];
                const int at = y0 + static_cast<int>(rng.uniformInt(0, y1 - y0 - width + 1));
                doors.push_back({xs[static_cast<std::size_t>(ix)].second, at, xs[static_cast<std::size_t>(ix) + 1].first, at + width});
            }
            else
            {
                const auto [x0, x1] = xs[static_cast<std::size_t>(ix)];
                const int at = x0 + static_cast<int>(rng.uniformInt(0, x1 - x0 - width + 1));
                doors.push_back({at, ys[static_cast<std::size_t>(iy)].second, at + width, ys[static_cast<std::size_t>(iy) + 1].first});
            }
            fill(doors.back()[0], doors.back()[1], doors.back()[2], doors.back()[3], false);
        }
        // Furniture, at least 6 cells from every door (so no doorway is plugged).
        constexpr int DOOR_CLEARANCE = 6;
        for (const auto &[y0, y1] : ys)
            for (const auto &[x0, x1] : xs)
            {
                const auto count = rng.uniformInt(0, 4);
                for (std::int64_t k = 0; k < count; ++k)
                {
                    const int w = static_cast<int>(rng.uniformInt(2, 9)), h = static_cast<int>(rng.uniformInt(2, 9));
                    const int fx = x0 + static_cast<int>(rng.uniformInt(0, std::max(1, x1 - x0 - w)));
                    const int fy = y0 + static_cast<int>(rng.uniformInt(0, std::max(1, y1 - y0 - h)));
                    bool nearDoor = false;
                    for (const auto &d : doors)
                        nearDoor = nearDoor || (fx < d[2] + DOOR_CLEARANCE && fx + w > d[0] - DOOR_CLEARANCE &&
                                                fy < d[3] + DOOR_CLEARANCE && fy + h > d[1] - DOOR_CLEARANCE);
                    if (!nearDoor)
                        fill(fx, fy, std::min(x1, fx + w), std::min(y1, fy + h), true);
                }
            }
        return g;
    }

    OccupancyGrid generateClutter(int size, std::uint64_t seed)
    {
        if (size < 16 || size > 4096)
            throw InputError("generateClutter: size " + std::to_string(size) + " outside 16..4096");
        RandomRectanglesParams p;
        p.minObstacles = size * size / 140;
        p.maxObstacles = size * size / 100 + 1;
        p.minSide = 1;
        p.maxSide = 7;
        OccupancyGrid g = generateRandomRectangles(size, p, seed);
        constexpr int BORDER = 3;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                if (x < BORDER || y < BORDER || x >= size - BORDER || y >= size - BORDER)
                    g.set(x, y, false);
        return g;
    }
}  // namespace avin::grid
