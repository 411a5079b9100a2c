#include "avin/ompl/footprint_world.h"

#include <cmath>
#include <string>

#include "avin/grid/error.h"

namespace avin::planning
{
    std::shared_ptr<const FootprintWorld> FootprintWorld::create(const grid::OccupancyGrid &map,
                                                                 const grid::Footprint &footprint,
                                                                 const FootprintWorldOptions &options)
    {
        if (map.width() <= 0 || map.height() <= 0)
            throw InputError("FootprintWorld: the map is empty");
        if (!std::isfinite(options.resolution) || options.resolution < 0.0)
            throw InputError("FootprintWorld: resolution must be finite and >= 0 (0 = the map's), got " +
                             std::to_string(options.resolution));
        if (!(options.sweepStep > 0.0) || options.sweepStep > 1.0)
            throw InputError("FootprintWorld: sweepStep must be in (0, 1] cells, got " +
                             std::to_string(options.sweepStep));
        if (footprint.wheelRadius() <= 0.0)
            throw InputError("FootprintWorld: footprint '" + footprint.name() +
                             "' has its wheels at the base centre (wheel radius 0): turns would be free");
        auto world = std::make_shared<FootprintWorld>();
        const double res = options.resolution > 0.0 ? options.resolution : map.resolution();
        // A relative tolerance: YAML resolutions like 0.05 and 0.2 are not exact in binary.
        if (res < map.resolution() * (1.0 - 1e-9))
            throw InputError("FootprintWorld: planning resolution " + std::to_string(res) +
                             " m is finer than the map's " + std::to_string(map.resolution()) +
                             " m (the map cannot be refined)");
        // On the planning grid's size, before the (costly) resampling of an absurd map.
        const double scale = map.resolution() / res;
        search::checkLatticeMemory(map.width() * scale, map.height() * scale, options.numHeadings, res,
                                   options.memoryLimitBytes);
        world->grid = std::abs(res - map.resolution()) <= map.resolution() * 1e-9 ? map : map.resampled(res);
        world->footprint = footprint;
        world->sweepStep = options.sweepStep;
        world->frame = LatticeFrame::fromGrid(world->grid, options.numHeadings);
        world->geometry = std::make_shared<search::SE2LatticeGeometry>(footprint, world->grid.resolution(),
                                                                       options.numHeadings, options.sweepStep);
        world->lattice =
            std::make_shared<search::SE2LatticeEnvironment>(world->grid, world->geometry, options.memoryLimitBytes);
        return world;
    }
}  // namespace avin::planning
