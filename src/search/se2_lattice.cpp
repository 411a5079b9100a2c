#include "avin/search/se2_lattice.h"

#include <algorithm>
#include <cmath>

#include "avin/grid/error.h"
#include "avin/search/astar.h"

namespace avin::search
{
    SE2LatticeGeometry::SE2LatticeGeometry(const grid::Footprint &footprint, double resolution, int numHeadings,
                                           double sweepStep)
      : footprint_(footprint), resolution_(resolution), numHeadings_(numHeadings)
    {
        if (!(resolution > 0.0) || !std::isfinite(resolution))
            throw InputError("SE2LatticeGeometry: resolution must be positive, got " + std::to_string(resolution));
        if (numHeadings < 4 || numHeadings > 256)
            throw InputError("SE2LatticeGeometry: numHeadings must be in 4..256, got " + std::to_string(numHeadings));
        if (!(sweepStep > 0.0) || sweepStep > 1.0)
            throw InputError("SE2LatticeGeometry: sweepStep must be in (0, 1] cells");
        const double dTheta = 2.0 * M_PI / numHeadings;
        const double wheelCells = footprint.wheelRadius() / resolution;
        turnCost_ = wheelCells * dTheta;
        for (int a = 0; a < NUM_MOVES_2D; ++a)
            motions_[a] = LatticeMotion{MOVE_DX[a], MOVE_DY[a], 0, moveCost2D(a)};
        motions_[ACTION_TURN_RIGHT] = LatticeMotion{0, 0, -1, turnCost_};
        motions_[ACTION_TURN_LEFT] = LatticeMotion{0, 0, +1, turnCost_};

        poseCells_.resize(numHeadings);
        swept_.resize(static_cast<std::size_t>(numHeadings) * NUM_ACTIONS_SE2);
        for (int h = 0; h < numHeadings; ++h)
        {
            const double th = headingAngle(h);
            poseCells_[h] = footprint.coveredCells(0.5, 0.5, th, resolution);
            for (int m = 0; m < NUM_ACTIONS_SE2; ++m)
            {
                const auto &mo = motions_[m];
                // Wheel travel of the motion in cells: the base distance for translations, the arc of the
                // outermost wheel for turns.
                const double travel = mo.dHeading != 0 ? turnCost_ : std::hypot(mo.dx, mo.dy);
                const int steps = std::max(1, static_cast<int>(std::ceil(travel / sweepStep - 1e-9)));
                std::vector<grid::CellOffset> cells;
                for (int i = 0; i <= steps; ++i)
                {
                    const double t = static_cast<double>(i) / steps;
                    const auto c = footprint.coveredCells(0.5 + t * mo.dx, 0.5 + t * mo.dy, th + t * mo.dHeading * dTheta,
                                                          resolution);
                    cells.insert(cells.end(), c.begin(), c.end());
                }
                std::sort(cells.begin(), cells.end());
                cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
                swept_[h * NUM_ACTIONS_SE2 + m] = std::move(cells);
            }
        }
        for (const auto &v : swept_)
            for (const auto &c : v)
                reach_ = std::max({reach_, std::abs(c.dx), std::abs(c.dy)});
    }

    double SE2LatticeGeometry::headingAngle(int h) const
    {
        return h * 2.0 * M_PI / numHeadings_;
    }

    int SE2LatticeGeometry::nearestHeading(double theta) const
    {
        const double k = std::round(theta / (2.0 * M_PI / numHeadings_));
        long long h = static_cast<long long>(k) % numHeadings_;
        if (h < 0)
            h += numHeadings_;
        return static_cast<int>(h);
    }

    SE2LatticeEnvironment::SE2LatticeEnvironment(const grid::OccupancyGrid &grid,
                                                 std::shared_ptr<const SE2LatticeGeometry> geometry)
      : geom_(std::move(geometry)), width_(grid.width()), height_(grid.height()), nh_(geom_->numHeadings())
    {
        // The lattice works in cells of the geometry's resolution. A metric map at another resolution
        // would silently be planned at the wrong scale: resample it first. Unit-resolution grids
        // (generators, ASCII maps) count as "already in cells".
        if (grid.resolution() != 1.0 && std::abs(grid.resolution() - geom_->resolution()) > 1e-9 * geom_->resolution())
            throw InputError("SE2LatticeEnvironment: the map has " + std::to_string(grid.resolution()) +
                             " m cells but the footprint lattice " + std::to_string(geom_->resolution()) +
                             " m cells; resample the map (OccupancyGrid::resampled) first");
        if (static_cast<long long>(width_) * height_ * nh_ > (1LL << 30))
            throw InputError("SE2LatticeEnvironment: " + std::to_string(width_) + "x" + std::to_string(height_) + "x" +
                             std::to_string(nh_) + " states exceed the 2^30 limit");
        margin_ = geom_->reachCells() + 1;
        pw_ = width_ + 2 * margin_;
        blocked_.assign(static_cast<std::size_t>(pw_) * static_cast<std::size_t>(height_ + 2 * margin_), 1);
        for (int iy = 0; iy < height_; ++iy)
            for (int ix = 0; ix < width_; ++ix)
                blocked_[padded(ix, iy)] = grid.occupied(ix, iy) ? 1 : 0;
        auto append = [&](const std::vector<grid::CellOffset> &cells) {
            for (const auto &c : cells)
                offsets_.push_back(c.dy * pw_ + c.dx);
        };
        poseStart_.push_back(0);
        for (int h = 0; h < nh_; ++h)
        {
            append(geom_->poseCells(h));
            poseStart_.push_back(static_cast<int>(offsets_.size()));
        }
        sweptStart_.push_back(static_cast<int>(offsets_.size()));
        for (int h = 0; h < nh_; ++h)
            for (int m = 0; m < NUM_ACTIONS_SE2; ++m)
            {
                append(geom_->sweptCells(h, m));
                sweptStart_.push_back(static_cast<int>(offsets_.size()));
            }
    }

    const grid::OccupancyGrid &SE2LatticeEnvironment::anyHeadingFreeGrid() const
    {
        // Goal-independent, so computed once per environment (thread-safe) and shared by copies.
        std::call_once(anyHeadingCache_->once, [this]() { anyHeadingCache_->grid = computeAnyHeadingFreeGrid(); });
        return anyHeadingCache_->grid;
    }

    grid::OccupancyGrid SE2LatticeEnvironment::computeAnyHeadingFreeGrid() const
    {
        grid::OccupancyGrid g(width_, height_);
        for (int iy = 0; iy < height_; ++iy)
            for (int ix = 0; ix < width_; ++ix)
            {
                bool any = false;
                for (int h = 0; h < nh_ && !any; ++h)
                    any = poseValid(ix, iy, h);
                g.set(ix, iy, !any);
            }
        return g;
    }

    SE2Heuristic::SE2Heuristic(const SE2LatticeEnvironment &env, int goalX, int goalY, int goalHeading, Kind kind)
      : env_(&env), goalX_(goalX), goalY_(goalY), goalH_(goalHeading), kind_(kind), turnCost_(env.geometry().turnCost())
    {
        if (kind == Kind::Dijkstra2D || kind == Kind::Dijkstra2DTurn)
        {
            // Relaxation: the base may move between any cells that admit some valid heading, corner
            // cutting allowed. Every lattice path maps to a path in this graph of no greater cost.
            const Grid2DEnvironment relaxed(env.anyHeadingFreeGrid(), /*allowCornerCutting=*/true);
            field_ = costToGoField2D(relaxed, goalX, goalY);
        }
    }

    const char *SE2Heuristic::name(Kind k)
    {
        switch (k)
        {
            case Kind::Zero:
                return "zero";
            case Kind::Octile:
                return "octile";
            case Kind::OctileTurn:
                return "octile_turn";
            case Kind::Dijkstra2D:
                return "dijkstra2d";
            case Kind::Dijkstra2DTurn:
                return "dijkstra2d_turn";
        }
        return "?";
    }

    SE2Heuristic::Kind SE2Heuristic::parse(const std::string &n)
    {
        for (Kind k : {Kind::Zero, Kind::Octile, Kind::OctileTurn, Kind::Dijkstra2D, Kind::Dijkstra2DTurn})
            if (n == name(k))
                return k;
        throw InputError("unknown SE(2) heuristic '" + n + "' (known: zero, octile, octile_turn, dijkstra2d, dijkstra2d_turn)");
    }
}  // namespace avin::search
