#include "avin/grid/generators.h"

#include <algorithm>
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
}  // namespace avin::grid
