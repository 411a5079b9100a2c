#include "avin/search/se2_lattice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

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

    void checkLatticeMemory(double width, double height, int numHeadings, double resolution, std::uint64_t limitBytes)
    {
        const double states = std::ceil(width) * std::ceil(height) * numHeadings;
        const double bytes = states * static_cast<double>(PLANNING_BYTES_PER_LATTICE_STATE);
        if (bytes <= static_cast<double>(limitBytes))
            return;
        char b[400];
        std::snprintf(b, sizeof b,
                      "a %.0f x %.0f map at %g m cells with %d headings has %.0f lattice states, about %.0f MiB to plan "
                      "on, more than the limit of %llu MiB (plan at a coarser resolution or crop the map)",
                      std::ceil(width), std::ceil(height), resolution, numHeadings, states, bytes / (1 << 20),
                      static_cast<unsigned long long>(limitBytes >> 20));
        throw InputError(b);
    }

    SE2LatticeEnvironment::SE2LatticeEnvironment(const grid::OccupancyGrid &grid,
                                                 std::shared_ptr<const SE2LatticeGeometry> geometry,
                                                 std::uint64_t memoryLimitBytes)
      : geom_(std::move(geometry)), width_(grid.width()), height_(grid.height()), nh_(geom_->numHeadings())
    {
        // The lattice works in cells of the geometry's resolution. A metric map at another resolution
        // would silently be planned at the wrong scale: resample it first. Unit-resolution grids
        // (generators, ASCII maps) count as "already in cells".
        if (grid.resolution() != 1.0 && std::abs(grid.resolution() - geom_->resolution()) > 1e-9 * geom_->resolution())
            throw InputError("SE2LatticeEnvironment: the map has " + std::to_string(grid.resolution()) +
                             " m cells but the footprint lattice " + std::to_string(geom_->resolution()) +
                             " m cells; resample the map (OccupancyGrid::resampled) first");
        checkLatticeMemory(width_, height_, nh_, geom_->resolution(), memoryLimitBytes);
        if (static_cast<long long>(width_) * height_ * nh_ > (1LL << 30))
            throw InputError("SE2LatticeEnvironment: " + std::to_string(width_) + "x" + std::to_string(height_) + "x" +
                             std::to_string(nh_) + " states exceed the 2^30 limit");
        nhDiv_ = detail::FastDivU32(static_cast<std::uint32_t>(nh_));
        widthDiv_ = detail::FastDivU32(static_cast<std::uint32_t>(width_));
        const auto &motions = geom_->motions();
        for (int m = 0; m < NUM_ACTIONS_SE2; ++m)
        {
            const auto &mo = motions[m];
            cost_[m] = mo.cost;
            // Rows: 0 = a heading without wrap-around, 1 = heading 0, 2 = heading nh - 1.
            for (int row = 0; row < 3; ++row)
            {
                const int h = row == 0 ? 1 : row == 1 ? 0 : nh_ - 1;
                const int s = h;  // state of cell 0 at heading h
                int next;
                if (mo.dHeading != 0)
                    next = s - h + ((h + mo.dHeading + nh_) % nh_);
                else
                    next = s + (mo.dy * width_ + mo.dx) * nh_;
                stateDelta_[row * NUM_ACTIONS_SE2 + m] = next - s;
            }
        }
        computeValidity(grid);
    }

    namespace
    {
        /** Bit k of the low byte of @p x, for k = 0..7, as bit 0 of byte k of the result. Multiplying by
         *  0x01..01 copies the byte into all eight (no overlap); the mask keeps bit k in byte k; adding
         *  0x7f to a byte of 0 or 2^k sets its bit 7 exactly when it is non-zero, without a carry out. */
        inline std::uint64_t spreadByte(std::uint64_t x)
        {
            const std::uint64_t t = ((x & 0xffu) * 0x0101010101010101ull) & 0x8040201008040201ull;
            return ((t + 0x7f7f7f7f7f7f7f7full) >> 7) & 0x0101010101010101ull;
        }
    }  // namespace

    void SE2LatticeEnvironment::computeValidity(const grid::OccupancyGrid &grid)
    {
        // A padded frame (margin = reach + 1 blocked cells on every side) as a bit-packed FREE map.
        // A cell offset (dx, dy) is the linear bit offset dy * pw + dx; for a base cell inside the map,
        // base + offset stays inside the frame. For 64 base cells of a row at once, the pose (motion)
        // is valid where the AND over its cell offsets of the free map shifted by the offset is 1.
        const int margin = geom_->reachCells() + 1;
        const int pw = width_ + 2 * margin;
        const int ph = height_ + 2 * margin;
        const std::size_t frameBits = static_cast<std::size_t>(pw) * static_cast<std::size_t>(ph);
        std::vector<std::uint64_t> freeBits(frameBits / 64 + 4, 0);  // zero guard words past the end
        auto padded = [&](int ix, int iy) {
            return static_cast<std::int64_t>(iy + margin) * pw + (ix + margin);
        };
        for (int iy = 0; iy < height_; ++iy)
            for (int ix = 0; ix < width_; ++ix)
                if (!grid.occupied(ix, iy))
                {
                    const auto p = static_cast<std::uint64_t>(padded(ix, iy));
                    freeBits[p >> 6] |= std::uint64_t{1} << (p & 63);
                }
        auto window = [&](std::int64_t bit) {  // 64 bits from bit position `bit` (>= 0)
            const auto b = static_cast<std::uint64_t>(bit);
            const std::size_t w = b >> 6;
            const unsigned sh = b & 63;
            return (freeBits[w] >> sh) | ((freeBits[w + 1] << 1) << (63 - sh));  // (no shift by 64)
        };

        // Offset lists per heading: the pose cells, and per motion the swept cells that are not pose
        // cells (every swept set contains its start pose: those are checked once, in the pose word).
        // Flat: list k is offsets[start[k] .. start[k + 1]), k = h for poses, nh + h * 10 + m for motions.
        // The lists hold indices into `distinct` (the distinct cell offsets, at most (2 reach + 1)^2),
        // so that each shifted free-map word is computed once per 64 cells and then only ANDed.
        std::vector<std::uint32_t> offsets;
        std::vector<std::int64_t> distinct;
        std::vector<std::size_t> start{0};
        std::vector<char> containsPose(static_cast<std::size_t>(nh_) * NUM_ACTIONS_SE2, 0);
        std::vector<std::vector<grid::CellOffset>> poses(static_cast<std::size_t>(nh_));
        auto appendList = [&](const std::vector<grid::CellOffset> &cells) {
            for (const auto &c : cells)
            {
                const std::int64_t o = static_cast<std::int64_t>(c.dy) * pw + c.dx;
                auto it = std::find(distinct.begin(), distinct.end(), o);
                if (it == distinct.end())
                    it = distinct.insert(distinct.end(), o);
                offsets.push_back(static_cast<std::uint32_t>(it - distinct.begin()));
            }
            start.push_back(offsets.size());
        };
        for (int h = 0; h < nh_; ++h)
        {
            auto &pose = poses[static_cast<std::size_t>(h)];
            pose = geom_->poseCells(h);
            std::sort(pose.begin(), pose.end());
            pose.erase(std::unique(pose.begin(), pose.end()), pose.end());
            appendList(pose);
        }
        std::vector<grid::CellOffset> extra;
        for (int h = 0; h < nh_; ++h)
        {
            const auto &pose = poses[static_cast<std::size_t>(h)];
            for (int m = 0; m < NUM_ACTIONS_SE2; ++m)
            {
                const auto &swept = geom_->sweptCells(h, m);  // sorted, unique (the geometry's invariant)
                const std::size_t k = static_cast<std::size_t>(h) * NUM_ACTIONS_SE2 + m;
                containsPose[k] = std::includes(swept.begin(), swept.end(), pose.begin(), pose.end());
                extra.clear();
                if (containsPose[k])
                    std::set_difference(swept.begin(), swept.end(), pose.begin(), pose.end(), std::back_inserter(extra));
                else
                    extra = swept;  // (not with the built-in geometry; kept exact for any other)
                appendList(extra);
            }
        }

        valid_.assign(static_cast<std::size_t>(numStates()), 0);
        const int wordsPerRow = (width_ + 63) / 64;
        const auto &motions = geom_->motions();
        // Columns where a translation by dx stays on the map, per 64-cell word of a row.
        std::vector<std::uint64_t> colOk(static_cast<std::size_t>(3 * wordsPerRow), 0);
        for (int dx = -1; dx <= 1; ++dx)
            for (int ix = 0; ix < width_; ++ix)
                if (ix + dx >= 0 && ix + dx < width_)
                    colOk[static_cast<std::size_t>((dx + 1) * wordsPerRow + ix / 64)] |= std::uint64_t{1} << (ix % 64);
        std::vector<std::uint64_t> words(static_cast<std::size_t>(NUM_ACTIONS_SE2 + 1));
        std::vector<std::uint64_t> shifted(distinct.size());
        for (int iy = 0; iy < height_; ++iy)
            for (int j = 0; j < wordsPerRow; ++j)
            {
                const std::int64_t base = padded(64 * j, iy);
                const int cells = std::min(64, width_ - 64 * j);
                for (std::size_t k = 0; k < distinct.size(); ++k)
                    shifted[k] = window(base + distinct[k]);
                for (int h = 0; h < nh_; ++h)
                {
                    std::uint64_t pose = ~std::uint64_t{0};
                    for (std::size_t i = start[static_cast<std::size_t>(h)]; i < start[static_cast<std::size_t>(h) + 1]; ++i)
                        pose &= shifted[offsets[i]];
                    for (int m = 0; m < NUM_ACTIONS_SE2; ++m)
                    {
                        const std::size_t k = static_cast<std::size_t>(h) * NUM_ACTIONS_SE2 + m;
                        std::uint64_t w = containsPose[k] ? pose : ~std::uint64_t{0};
                        const std::size_t list = static_cast<std::size_t>(nh_) + k;
                        for (std::size_t i = start[list]; i < start[list + 1] && w != 0; ++i)
                            w &= shifted[offsets[i]];
                        const auto &mo = motions[m];
                        if (iy + mo.dy < 0 || iy + mo.dy >= height_)
                            w = 0;
                        w &= colOk[static_cast<std::size_t>((mo.dx + 1) * wordsPerRow + j)];
                        words[static_cast<std::size_t>(m)] = w;
                    }
                    words[NUM_ACTIONS_SE2] = pose;
                    const unsigned wrap = h == 0 ? 1u : h == nh_ - 1 ? 2u : 0u;
                    const unsigned fixed = wrap << WRAP_SHIFT;
                    std::uint16_t *out = valid_.data() + static_cast<std::size_t>(stateId(64 * j, iy, h));
                    const std::size_t stride = static_cast<std::size_t>(nh_);
                    std::uint64_t any = pose;
                    for (int m = 0; m < NUM_ACTIONS_SE2; ++m)
                        any |= words[static_cast<std::size_t>(m)];
                    if (any == 0)
                    {
                        for (int c = 0; c < cells; ++c)
                            out[static_cast<std::size_t>(c) * stride] = static_cast<std::uint16_t>(fixed);
                        continue;
                    }
                    // Transpose 8 cells at a time: spread each plane's byte to one bit per byte lane
                    // (spreadByte), gather the low byte (motions 0..7) and the high byte (motions 8, 9,
                    // the wrap row, the pose bit) of the 8 validity words, then write them out.
                    constexpr std::uint64_t LANE_BIT0 = 0x0101010101010101ull;
                    const std::uint64_t hiFixed = LANE_BIT0 * (fixed >> 8);
                    for (int c = 0; c < cells; c += 8)
                    {
                        std::uint64_t lo = 0, hi = hiFixed;
                        for (int m = 0; m < 8; ++m)
                            lo |= spreadByte(words[static_cast<std::size_t>(m)] >> c) << m;
                        hi |= spreadByte(words[8] >> c) << (8 - 8);
                        hi |= spreadByte(words[9] >> c) << (9 - 8);
                        hi |= spreadByte(pose >> c) << (15 - 8);
                        const int n = std::min(8, cells - c);
                        for (int k = 0; k < n; ++k)
                            out[static_cast<std::size_t>(c + k) * stride] =
                                static_cast<std::uint16_t>(((lo >> (8 * k)) & 0xffu) | (((hi >> (8 * k)) & 0xffu) << 8));
                    }
                }
            }
    }

    const grid::OccupancyGrid &SE2LatticeEnvironment::anyHeadingFreeGrid() const
    {
        // Goal-independent, so computed once per environment (thread-safe) and shared by copies.
        std::call_once(anyHeadingCache_->once, [this]() {
            grid::OccupancyGrid g(width_, height_);
            for (int iy = 0; iy < height_; ++iy)
                for (int ix = 0; ix < width_; ++ix)
                {
                    const std::uint16_t *v = valid_.data() + static_cast<std::size_t>(stateId(ix, iy, 0));
                    bool any = false;
                    for (int h = 0; h < nh_ && !any; ++h)
                        any = (v[h] & POSE_VALID_BIT) != 0;
                    g.set(ix, iy, !any);
                }
            anyHeadingCache_->grid = std::move(g);
            // Relaxation: the base may move between any cells that admit some valid heading, corner
            // cutting allowed. Every lattice path maps to a path in this graph of no greater cost.
            anyHeadingCache_->relaxed =
                std::make_unique<Grid2DEnvironment>(anyHeadingCache_->grid, /*allowCornerCutting=*/true);
        });
        return anyHeadingCache_->grid;
    }

    const Grid2DEnvironment &SE2LatticeEnvironment::relaxedGrid2D() const
    {
        anyHeadingFreeGrid();
        return *anyHeadingCache_->relaxed;
    }

    const std::vector<std::uint8_t> &SE2LatticeEnvironment::footprintMoveMasks() const
    {
        std::call_once(anyHeadingCache_->footprintOnce, [this]() {
            // Move a of cell c: some heading translates along it from c, or along a ^ 4 back from the
            // target (symmetric, as the backward search needs; the swept cells of the two directions are
            // the same, so this only guards against rounding in their rasterisation).
            std::vector<std::uint8_t> masks(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), 0);
            for (std::size_t c = 0; c < masks.size(); ++c)
            {
                unsigned any = 0;
                const std::uint16_t *v = valid_.data() + c * static_cast<std::size_t>(nh_);
                for (int h = 0; h < nh_; ++h)
                    any |= v[h];
                masks[c] = static_cast<std::uint8_t>(any & 0xffu);
            }
            for (int iy = 0; iy < height_; ++iy)
                for (int ix = 0; ix < width_; ++ix)
                    for (int a = 0; a < NUM_MOVES_2D; ++a)
                    {
                        const std::size_t c = static_cast<std::size_t>(iy) * width_ + ix;
                        if (!((masks[c] >> a) & 1u))
                            continue;
                        const std::size_t t = static_cast<std::size_t>(iy + MOVE_DY[a]) * width_ + (ix + MOVE_DX[a]);
                        masks[t] = static_cast<std::uint8_t>(masks[t] | (1u << (a ^ 4)));
                    }
            anyHeadingCache_->footprintMasks = std::move(masks);
        });
        return anyHeadingCache_->footprintMasks;
    }

    const std::vector<double> SE2Heuristic::EMPTY_FIELD;

    SE2Heuristic::SE2Heuristic(const SE2LatticeEnvironment &env, int goalX, int goalY, int goalHeading, Kind kind,
                               const std::function<bool()> &stop, Evaluation evaluation, int focusState)
      : goalX_(goalX),
        goalY_(goalY),
        goalH_(goalHeading),
        kind_(kind),
        turnCost_(env.geometry().turnCost()),
        nh_(static_cast<std::uint32_t>(env.numHeadings())),
        width_(static_cast<std::uint32_t>(env.width())),
        nhDiv_(nh_),
        widthDiv_(width_)
    {
        turn_.resize(nh_);
        for (int h = 0; h < env.numHeadings(); ++h)
            turn_[static_cast<std::size_t>(h)] = turnCost_ * env.geometry().headingDistance(h, goalH_);
        if (!hasField(kind))
            return;
        // The 2D graph (cached in the environment): the any-heading relaxation (relaxedGrid2D) or the
        // footprint-aware one. A goal cell outside the graph (no valid heading) reaches nothing.
        const bool footprint = kind == Kind::Footprint2D || kind == Kind::Footprint2DTurn;
        const Grid2DEnvironment &relaxed = env.relaxedGrid2D();
        const std::uint8_t *masks = footprint ? env.footprintMoveMasks().data() : relaxed.moveMaskData();
        const bool goalInGraph = relaxed.isFree(goalX, goalY);
        int fx = -1, fy = -1;
        if (evaluation == Evaluation::Lazy && focusState >= 0 && focusState < env.numStates())
        {
            fx = env.cellX(focusState);
            fy = env.cellY(focusState);
        }
        costToGo_ = std::make_unique<ResumableCostToGo2D>(env.width(), env.height(), masks, goalInGraph ? goalX : -1,
                                                          goalInGraph ? goalY : -1, fx, fy, stop);
        if (evaluation == Evaluation::Complete)
            costToGo_->complete();
    }

    const std::vector<double> &SE2Heuristic::field() const
    {
        if (!costToGo_)
            return EMPTY_FIELD;
        costToGo_->complete();
        return costToGo_->values();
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
            case Kind::Footprint2D:
                return "footprint2d";
            case Kind::Footprint2DTurn:
                return "footprint2d_turn";
        }
        return "?";
    }

    namespace
    {
        constexpr SE2Heuristic::Kind ALL_HEURISTIC_KINDS[] = {
            SE2Heuristic::Kind::Zero,           SE2Heuristic::Kind::Octile,      SE2Heuristic::Kind::OctileTurn,
            SE2Heuristic::Kind::Dijkstra2D,     SE2Heuristic::Kind::Dijkstra2DTurn, SE2Heuristic::Kind::Footprint2D,
            SE2Heuristic::Kind::Footprint2DTurn};
    }  // namespace

    const char *SE2Heuristic::names()
    {
        static const std::string joined = [] {
            std::string out;
            for (Kind k : ALL_HEURISTIC_KINDS)
                out += (out.empty() ? "" : ",") + std::string(name(k));
            return out;
        }();
        return joined.c_str();
    }

    SE2Heuristic::Kind SE2Heuristic::parse(const std::string &n)
    {
        for (Kind k : ALL_HEURISTIC_KINDS)
            if (n == name(k))
                return k;
        throw InputError("unknown SE(2) heuristic '" + n + "' (known: " + names() + ")");
    }
}  // namespace avin::search
