// Independent correctness tests of the search layer against a brute-force reference.
//
// Everything the reference needs is rebuilt here from the occupancy grid and the written motion rules:
// the explicit adjacency (2D: 8-connected, 1 / sqrt 2, optional corner cutting; SE(2): 16 headings,
// 8 translations + 2 turns, Centauro wheel boxes rasterised by polygon clipping, motions swept at
// <= 1/4 cell of wheel travel), and the shortest paths (a naive O(N^2) Dijkstra and Bellman-Ford).
// None of it calls into the code under test (AStar, Grid2DEnvironment, SE2LatticeGeometry's tables,
// SE2Heuristic, costToGoField2D); those are only ever compared against it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "avin/grid/footprint.h"
#include "avin/grid/generators.h"
#include "avin/grid/map_io.h"
#include "avin/grid/occupancy_grid.h"
#include "avin/grid/random.h"
#include "avin/search/astar.h"
#include "avin/search/cost_to_go_2d.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

namespace
{
    using avin::grid::OccupancyGrid;
    using avin::grid::Rng;

    constexpr double INF = std::numeric_limits<double>::infinity();
    constexpr double COST_TOL = 1e-9;
    const double SQRT2 = std::sqrt(2.0);

    // ------------------------------------------------------------------------------------------------
    // Reference graphs and shortest paths
    // ------------------------------------------------------------------------------------------------

    struct RefEdge
    {
        int to;
        double cost;
    };

    struct RefGraph
    {
        std::vector<std::vector<RefEdge>> out;
        int size() const
        {
            return static_cast<int>(out.size());
        }
    };

    RefGraph reversed(const RefGraph &g)
    {
        RefGraph r;
        r.out.resize(g.out.size());
        for (int u = 0; u < g.size(); ++u)
            for (const auto &e : g.out[u])
                r.out[e.to].push_back({u, e.cost});
        return r;
    }

    // Textbook Dijkstra with a linear scan for the minimum: slow, but too simple to get wrong.
    std::vector<double> naiveDijkstra(const RefGraph &g, int source)
    {
        const int n = g.size();
        std::vector<double> dist(n, INF);
        std::vector<char> done(n, 0);
        dist[source] = 0.0;
        for (;;)
        {
            int u = -1;
            double best = INF;
            for (int i = 0; i < n; ++i)
                if (!done[i] && dist[i] < best)
                {
                    best = dist[i];
                    u = i;
                }
            if (u < 0)
                break;
            done[u] = 1;
            for (const auto &e : g.out[u])
                dist[e.to] = std::min(dist[e.to], dist[u] + e.cost);
        }
        return dist;
    }

    // Bellman-Ford: a second, structurally different reference (used to cross-check the first).
    std::vector<double> bellmanFord(const RefGraph &g, int source)
    {
        const int n = g.size();
        std::vector<double> dist(n, INF);
        dist[source] = 0.0;
        for (int pass = 0; pass < n; ++pass)
        {
            bool changed = false;
            for (int u = 0; u < n; ++u)
            {
                if (dist[u] == INF)
                    continue;
                for (const auto &e : g.out[u])
                    if (dist[u] + e.cost < dist[e.to] - 1e-13)
                    {
                        dist[e.to] = dist[u] + e.cost;
                        changed = true;
                    }
            }
            if (!changed)
                break;
        }
        return dist;
    }

    /** Cost of a path given as reference ids, or NaN if a step is not an edge of @p g. */
    double refPathCost(const RefGraph &g, const std::vector<int> &path)
    {
        double total = 0.0;
        for (std::size_t i = 1; i < path.size(); ++i)
        {
            double step = INF;
            for (const auto &e : g.out[path[i - 1]])
                if (e.to == path[i])
                    step = std::min(step, e.cost);
            if (step == INF)
                return std::nan("");
            total += step;
        }
        return total;
    }

    bool sameCost(double a, double b)
    {
        if (a == INF || b == INF)
            return a == b;
        return std::abs(a - b) <= COST_TOL;
    }

    bool blockedCell(const OccupancyGrid &g, int x, int y)
    {
        if (x < 0 || y < 0 || x >= g.width() || y >= g.height())
            return true;  // outside the map is an obstacle
        return g.data()[static_cast<std::size_t>(y) * g.width() + x] != 0;
    }

    // ------------------------------------------------------------------------------------------------
    // 2D reference: ref id = iy * width + ix
    // ------------------------------------------------------------------------------------------------

    RefGraph buildRef2D(const OccupancyGrid &g, bool cornerCutting)
    {
        const int w = g.width(), h = g.height();
        RefGraph r;
        r.out.resize(static_cast<std::size_t>(w) * h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
            {
                if (blockedCell(g, x, y))
                    continue;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx)
                    {
                        if ((dx == 0 && dy == 0) || blockedCell(g, x + dx, y + dy))
                            continue;
                        const bool diagonal = dx != 0 && dy != 0;
                        if (diagonal && !cornerCutting && (blockedCell(g, x + dx, y) || blockedCell(g, x, y + dy)))
                            continue;
                        r.out[y * w + x].push_back({(y + dy) * w + (x + dx), diagonal ? SQRT2 : 1.0});
                    }
            }
        return r;
    }

    /** Path of Grid2DEnvironment state ids -> reference ids. */
    std::vector<int> toRef2D(const avin::search::Grid2DEnvironment &env, const std::vector<int> &path)
    {
        std::vector<int> out;
        for (int s : path)
            out.push_back(env.cellY(s) * env.width() + env.cellX(s));
        return out;
    }

    std::vector<int> freeCells(const OccupancyGrid &g)
    {
        std::vector<int> out;
        for (int y = 0; y < g.height(); ++y)
            for (int x = 0; x < g.width(); ++x)
                if (!blockedCell(g, x, y))
                    out.push_back(y * g.width() + x);
        return out;
    }

    /** Checks every query kind of the 2D A* on one map against the reference. */
    void checkMap2D(const OccupancyGrid &g, bool cornerCutting, std::uint64_t seed, int numGoals, const std::string &what)
    {
        using namespace avin::search;
        SCOPED_TRACE(what + (cornerCutting ? " corner cutting on" : " corner cutting off"));
        const int w = g.width();
        const std::vector<int> cells = freeCells(g);
        ASSERT_GE(cells.size(), 2u);
        const RefGraph ref = buildRef2D(g, cornerCutting);
        Rng rng(seed);
        int start = (g.height() / 2) * w + w / 2;
        if (blockedCell(g, start % w, start / w))
            start = cells[rng.uniformInt(0, static_cast<std::int64_t>(cells.size()))];
        const std::vector<double> refFrom = naiveDijkstra(ref, start);
        {
            const std::vector<double> bf = bellmanFord(ref, start);
            for (int i = 0; i < ref.size(); ++i)
                ASSERT_TRUE(sameCost(refFrom[i], bf[i])) << "the two references disagree at " << i;
        }

        const Grid2DEnvironment env(g, cornerCutting);
        ASSERT_EQ(env.numStates(), w * g.height());
        // The move rule's three forms (the precomputed masks, moveValid, moveValid2D on the map that
        // rollouts use) give exactly the reference's edges.
        const auto blockedOnMap = [&g](int x, int y) { return blockedCell(g, x, y); };
        for (int y = 0; y < g.height(); ++y)
            for (int x = 0; x < w; ++x)
            {
                if (blockedCell(g, x, y))
                {
                    ASSERT_EQ(env.moveMask(env.stateId(x, y)), 0u);
                    continue;
                }
                for (int a = 0; a < NUM_MOVES_2D; ++a)
                {
                    const int target = (y + MOVE_DY[a]) * w + (x + MOVE_DX[a]);
                    const auto &edges = ref.out[static_cast<std::size_t>(y * w + x)];
                    const bool inRef = std::any_of(edges.begin(), edges.end(), [&](const auto &e) { return e.to == target; });
                    ASSERT_EQ(((env.moveMask(env.stateId(x, y)) >> a) & 1u) != 0, inRef) << x << "," << y << " move " << a;
                    ASSERT_EQ(env.moveValid(x, y, a), inRef) << x << "," << y << " move " << a;
                    ASSERT_EQ(moveValid2D(blockedOnMap, x, y, a, cornerCutting), inRef) << x << "," << y << " move " << a;
                }
            }
        AStar<Grid2DEnvironment> astar(env);  // one search object for all queries: exercises the stamping
        const int sStart = env.stateId(start % w, start / w);

        // Dijkstra from the start: every cost, and a valid path to every reached cell.
        astar.dijkstra(sStart);
        for (int y = 0; y < g.height(); ++y)
            for (int x = 0; x < w; ++x)
            {
                const int s = env.stateId(x, y);
                ASSERT_EQ(env.cellX(s), x);
                ASSERT_EQ(env.cellY(s), y);
                const double want = refFrom[y * w + x];
                ASSERT_TRUE(sameCost(astar.cost(s), want)) << "dijkstra cost at (" << x << ", " << y << "): "
                                                           << astar.cost(s) << " vs reference " << want;
                const auto path = toRef2D(env, astar.pathTo(s));
                if (want == INF)
                {
                    EXPECT_TRUE(path.empty());
                    continue;
                }
                ASSERT_FALSE(path.empty());
                EXPECT_EQ(path.front(), start);
                EXPECT_EQ(path.back(), y * w + x);
                EXPECT_NEAR(refPathCost(ref, path), want, COST_TOL);
            }

        // Point-to-point queries with every heuristic; some goals are unreachable on these maps.
        for (int k = 0; k < numGoals; ++k)
        {
            const int goal = cells[rng.uniformInt(0, static_cast<std::int64_t>(cells.size()))];
            const int gx = goal % w, gy = goal / w;
            const int sGoal = env.stateId(gx, gy);
            const double want = refFrom[goal];
            const std::vector<double> field = costToGoField2D(env, gx, gy);
            auto fieldH = [&field](int s) { return field[s]; };
            auto euclidH = [&env, gx, gy](int s) { return euclideanDistance(env.cellX(s) - gx, env.cellY(s) - gy); };
            std::vector<SearchResult> results;
            results.push_back(astar.solve(sStart, sGoal, ZeroHeuristic{}));
            results.push_back(astar.solve(sStart, sGoal, OctileHeuristic2D{&env, gx, gy}));
            results.push_back(astar.solve(sStart, sGoal, euclidH));
            results.push_back(astar.solve(sStart, sGoal, fieldH));
            for (std::size_t i = 0; i < results.size(); ++i)
            {
                const auto &r = results[i];
                SCOPED_TRACE("heuristic #" + std::to_string(i) + " goal (" + std::to_string(gx) + ", " +
                             std::to_string(gy) + ")");
                ASSERT_EQ(r.found, want != INF);
                ASSERT_TRUE(sameCost(r.cost, want)) << r.cost << " vs reference " << want;
                if (!r.found)
                {
                    EXPECT_TRUE(r.path.empty());
                    continue;
                }
                const auto path = toRef2D(env, r.path);
                EXPECT_EQ(path.front(), start);
                EXPECT_EQ(path.back(), goal);
                EXPECT_NEAR(refPathCost(ref, path), r.cost, COST_TOL);
            }

            // Weighted A*: still a valid path, within the weight of the optimum.
            SearchOptions opt;
            opt.weight = 2.0;
            const auto wr = astar.solve(sStart, sGoal, OctileHeuristic2D{&env, gx, gy}, opt);
            ASSERT_EQ(wr.found, want != INF);
            if (wr.found)
            {
                EXPECT_GE(wr.cost, want - COST_TOL);
                EXPECT_LE(wr.cost, 2.0 * want + COST_TOL);
                EXPECT_NEAR(refPathCost(ref, toRef2D(env, wr.path)), wr.cost, COST_TOL);
            }

            // costToGoField2D is the exact backward field; the octile distance never exceeds it.
            if (k < 3)
            {
                const std::vector<double> ctg = naiveDijkstra(reversed(ref), goal);
                for (int y = 0; y < g.height(); ++y)
                    for (int x = 0; x < w; ++x)
                    {
                        const int s = env.stateId(x, y);
                        const double c = ctg[y * w + x];
                        ASSERT_TRUE(sameCost(field[s], c)) << "costToGoField2D at (" << x << ", " << y << ")";
                        if (c != INF)
                        {
                            ASSERT_LE(octileDistance(x - gx, y - gy), c + COST_TOL);
                        }
                    }
                // The resumable field gives the same values, asked in any order, whatever its focus:
                // towards the start, cells asked from the far end first; towards nothing (Dijkstra order).
                ResumableCostToGo2D towardsStart(w, g.height(), env.moveMaskData(), gx, gy, start % w, start / w);
                ResumableCostToGo2D unfocused(w, g.height(), env.moveMaskData(), gx, gy);
                for (int i = env.numStates() - 1; i >= 0; --i)
                {
                    ASSERT_TRUE(sameCost(towardsStart.at(i), ctg[i])) << "resumable field (focused) at cell " << i;
                    ASSERT_TRUE(sameCost(unfocused.at(env.numStates() - 1 - i), ctg[env.numStates() - 1 - i]))
                        << "resumable field at cell " << env.numStates() - 1 - i;
                }
                // Asking for the start alone searches no more cells than the map has, and at most those
                // a complete search closes.
                ResumableCostToGo2D lazy(w, g.height(), env.moveMaskData(), gx, gy, start % w, start / w);
                ASSERT_TRUE(sameCost(lazy.at(sStart), ctg[start]));
                ResumableCostToGo2D whole(w, g.height(), env.moveMaskData(), gx, gy);
                whole.complete();
                EXPECT_LE(lazy.expansions(), whole.expansions());
                for (int i = 0; i < env.numStates(); ++i)
                    ASSERT_TRUE(sameCost(whole.values()[static_cast<std::size_t>(i)], ctg[i])) << "completed field at " << i;
            }
        }

        // A goal set (GoalTest predicate): the cost is the cheapest member's.
        std::vector<char> isGoal(ref.size(), 0);
        double wantSet = INF;
        for (int k = 0; k < 4; ++k)
        {
            const int goal = cells[rng.uniformInt(0, static_cast<std::int64_t>(cells.size()))];
            isGoal[goal] = 1;
            wantSet = std::min(wantSet, refFrom[goal]);
        }
        const auto rs = astar.solve(sStart, [&](int s) { return isGoal[env.cellY(s) * w + env.cellX(s)] != 0; },
                                    ZeroHeuristic{});
        ASSERT_EQ(rs.found, wantSet != INF);
        EXPECT_TRUE(sameCost(rs.cost, wantSet));
    }

    // ------------------------------------------------------------------------------------------------
    // SE(2) reference: own rasterisation of the Centauro wheels and own motion table.
    // ------------------------------------------------------------------------------------------------

    constexpr int NH = 16;
    constexpr int NM = 10;
    constexpr double RES = 0.2;        // metres per cell
    constexpr double SWEEP_STEP = 0.25;  // cells of wheel travel between samples
    constexpr double AREA_EPS = 1e-10;  // cells^2; a box that only touches a cell shares no area with it

    struct RefWheel
    {
        double x, y, yaw, length, width;  // metres, radians
    };
    // Centauro as the paper gives it, written down independently of Footprint::centauro().
    const std::array<RefWheel, 4> CENTAURO = {{{0.4, 0.4, 0.0, 0.03, 0.03},
                                               {-0.4, 0.4, 0.0, 0.03, 0.03},
                                               {-0.4, -0.4, 0.0, 0.03, 0.03},
                                               {0.4, -0.4, 0.0, 0.03, 0.03}}};

    struct RefMotion
    {
        int dx, dy, dh;
        double cost;
    };

    struct Pt
    {
        double x, y;
    };

    // Sutherland-Hodgman clip of a convex polygon to the half-plane nx * x + ny * y <= c.
    std::vector<Pt> clipHalfPlane(const std::vector<Pt> &poly, double nx, double ny, double c)
    {
        std::vector<Pt> out;
        const std::size_t n = poly.size();
        for (std::size_t i = 0; i < n; ++i)
        {
            const Pt p = poly[i], q = poly[(i + 1) % n];
            const double fp = nx * p.x + ny * p.y - c, fq = nx * q.x + ny * q.y - c;
            if (fp <= 0)
                out.push_back(p);
            if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0))
            {
                const double t = fp / (fp - fq);
                out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
            }
        }
        return out;
    }

    double polygonArea(const std::vector<Pt> &poly)
    {
        double a = 0.0;
        for (std::size_t i = 0; i < poly.size(); ++i)
        {
            const Pt p = poly[i], q = poly[(i + 1) % poly.size()];
            a += p.x * q.y - q.x * p.y;
        }
        return 0.5 * std::abs(a);
    }

    using CellSet = std::vector<std::pair<int, int>>;  // sorted (dx, dy)

    /** Cells sharing an area with some wheel box, base centre at (cx, cy) [cells], heading theta. */
    void addFootprintCells(double cx, double cy, double theta, CellSet &cells)
    {
        for (const auto &wheel : CENTAURO)
        {
            const double c = std::cos(theta), s = std::sin(theta);
            const double wx = cx + (c * wheel.x - s * wheel.y) / RES;
            const double wy = cy + (s * wheel.x + c * wheel.y) / RES;
            const double cb = std::cos(theta + wheel.yaw), sb = std::sin(theta + wheel.yaw);
            const double hl = 0.5 * wheel.length / RES, hw = 0.5 * wheel.width / RES;
            std::vector<Pt> box;
            for (auto [u, v] : {std::pair{hl, hw}, {-hl, hw}, {-hl, -hw}, {hl, -hw}})
                box.push_back({wx + cb * u - sb * v, wy + sb * u + cb * v});
            double x0 = INF, x1 = -INF, y0 = INF, y1 = -INF;
            for (const auto &p : box)
            {
                x0 = std::min(x0, p.x);
                x1 = std::max(x1, p.x);
                y0 = std::min(y0, p.y);
                y1 = std::max(y1, p.y);
            }
            for (int iy = static_cast<int>(std::floor(y0)); iy <= static_cast<int>(std::floor(y1)); ++iy)
                for (int ix = static_cast<int>(std::floor(x0)); ix <= static_cast<int>(std::floor(x1)); ++ix)
                {
                    auto p = clipHalfPlane(box, -1, 0, -ix);
                    p = clipHalfPlane(p, 1, 0, ix + 1);
                    p = clipHalfPlane(p, 0, -1, -iy);
                    p = clipHalfPlane(p, 0, 1, iy + 1);
                    if (p.size() >= 3 && polygonArea(p) > AREA_EPS)
                        cells.emplace_back(ix, iy);
                }
        }
    }

    void normalise(CellSet &cells)
    {
        std::sort(cells.begin(), cells.end());
        cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    }

    /** The lattice tables, derived from the written rules only. */
    struct RefTables
    {
        std::array<RefMotion, NM> motions{};
        double turnCost{0.0};
        std::array<CellSet, NH> pose;
        std::array<std::array<CellSet, NM>, NH> swept;
    };

    /** @param subdivide extra samples per step: 1 is the lattice's rule (the fewest equal steps of at most
     *  1/4 cell of wheel travel); k > 1 samples k times as densely (a superset of the poses). */
    RefTables buildRefTables(int subdivide = 1)
    {
        RefTables t;
        double wheelR = 0.0;
        for (const auto &w : CENTAURO)
            wheelR = std::max(wheelR, std::sqrt(w.x * w.x + w.y * w.y));
        const double dTheta = 2.0 * M_PI / NH;
        t.turnCost = wheelR / RES * dTheta;
        // Translations counter-clockwise from +x, then turn right (-1), turn left (+1).
        const int dxs[8] = {1, 1, 0, -1, -1, -1, 0, 1}, dys[8] = {0, 1, 1, 1, 0, -1, -1, -1};
        for (int m = 0; m < 8; ++m)
            t.motions[m] = {dxs[m], dys[m], 0, (dxs[m] != 0 && dys[m] != 0) ? SQRT2 : 1.0};
        t.motions[8] = {0, 0, -1, t.turnCost};
        t.motions[9] = {0, 0, +1, t.turnCost};
        for (int h = 0; h < NH; ++h)
        {
            addFootprintCells(0.5, 0.5, h * dTheta, t.pose[h]);
            normalise(t.pose[h]);
            for (int m = 0; m < NM; ++m)
            {
                const RefMotion &mo = t.motions[m];
                const double travel = mo.dh != 0 ? t.turnCost : std::sqrt(double(mo.dx * mo.dx + mo.dy * mo.dy));
                int n = 1;
                while (travel / n > SWEEP_STEP * (1.0 + 1e-12))
                    ++n;
                n *= subdivide;
                for (int i = 0; i <= n; ++i)
                {
                    const double f = static_cast<double>(i) / n;
                    addFootprintCells(0.5 + f * mo.dx, 0.5 + f * mo.dy, (h + f * mo.dh) * dTheta, t.swept[h][m]);
                }
                normalise(t.swept[h][m]);
            }
        }
        return t;
    }

    const RefTables &refTables()
    {
        static const RefTables t = buildRefTables();
        return t;
    }

    struct RefLattice
    {
        int w{0}, h{0};
        std::vector<char> poseOk;  // per ref id
        RefGraph graph;
        int id(int ix, int iy, int hd) const
        {
            return (iy * w + ix) * NH + hd;
        }
        int x(int id) const
        {
            return (id / NH) % w;
        }
        int y(int id) const
        {
            return (id / NH) / w;
        }
        int heading(int id) const
        {
            return id % NH;
        }
    };

    bool cellsFree(const OccupancyGrid &g, int x, int y, const CellSet &cells)
    {
        for (const auto &c : cells)
            if (blockedCell(g, x + c.first, y + c.second))
                return false;
        return true;
    }

    RefLattice buildRefLattice(const OccupancyGrid &g)
    {
        const RefTables &t = refTables();
        RefLattice L;
        L.w = g.width();
        L.h = g.height();
        const int n = L.w * L.h * NH;
        L.poseOk.assign(n, 0);
        L.graph.out.resize(n);
        for (int y = 0; y < L.h; ++y)
            for (int x = 0; x < L.w; ++x)
                for (int hd = 0; hd < NH; ++hd)
                {
                    if (!cellsFree(g, x, y, t.pose[hd]))
                        continue;
                    L.poseOk[L.id(x, y, hd)] = 1;
                    for (int m = 0; m < NM; ++m)
                    {
                        const RefMotion &mo = t.motions[m];
                        const int nx = x + mo.dx, ny = y + mo.dy;
                        if (nx < 0 || ny < 0 || nx >= L.w || ny >= L.h || !cellsFree(g, x, y, t.swept[hd][m]))
                            continue;
                        L.graph.out[L.id(x, y, hd)].push_back({L.id(nx, ny, (hd + mo.dh + NH) % NH), mo.cost});
                    }
                }
        return L;
    }

    std::vector<int> toRefSE2(const avin::search::SE2LatticeEnvironment &env, const RefLattice &L,
                              const std::vector<int> &path)
    {
        std::vector<int> out;
        for (int s : path)
            out.push_back(L.id(env.cellX(s), env.cellY(s), env.heading(s)));
        return out;
    }

    std::shared_ptr<const avin::search::SE2LatticeGeometry> centauroGeometry()
    {
        static const auto geom =
            std::make_shared<const avin::search::SE2LatticeGeometry>(avin::grid::Footprint::centauro(), RES);
        return geom;
    }

    const std::array<avin::search::SE2Heuristic::Kind, 7> ALL_KINDS = {
        avin::search::SE2Heuristic::Kind::Zero,          avin::search::SE2Heuristic::Kind::Octile,
        avin::search::SE2Heuristic::Kind::OctileTurn,    avin::search::SE2Heuristic::Kind::Dijkstra2D,
        avin::search::SE2Heuristic::Kind::Dijkstra2DTurn, avin::search::SE2Heuristic::Kind::Footprint2D,
        avin::search::SE2Heuristic::Kind::Footprint2DTurn};

    /** Reference footprint-aware relaxation: a cell edge exists where some heading has a valid
     *  translation of the reference lattice along it (either direction), backward from the goal cell. */
    std::vector<double> refFootprintField(const RefLattice &L, int gx, int gy)
    {
        RefGraph g2;
        g2.out.resize(static_cast<std::size_t>(L.w) * L.h);
        std::set<std::pair<int, int>> edges;
        for (int u = 0; u < L.graph.size(); ++u)
            for (const auto &e : L.graph.out[u])
                if (L.heading(e.to) == L.heading(u))
                {
                    const int a = L.y(u) * L.w + L.x(u), b = L.y(e.to) * L.w + L.x(e.to);
                    edges.insert({a, b});
                    edges.insert({b, a});
                }
        for (const auto &[a, b] : edges)
        {
            const bool diagonal = a % L.w != b % L.w && a / L.w != b / L.w;
            g2.out[a].push_back({b, diagonal ? std::sqrt(2.0) : 1.0});
        }
        bool any = false;
        for (int hd = 0; hd < NH; ++hd)
            any = any || L.poseOk[L.id(gx, gy, hd)];
        if (!any)
            return std::vector<double>(static_cast<std::size_t>(L.w) * L.h, INF);
        return naiveDijkstra(g2, gy * L.w + gx);
    }

    /** Reference relaxation of the Dijkstra2D heuristics: 8-connected moves with corner cutting between
     *  cells where some heading is a valid pose, backward from the goal cell. */
    std::vector<double> refRelaxedField(const RefLattice &L, int gx, int gy)
    {
        OccupancyGrid relaxed(L.w, L.h);
        for (int y = 0; y < L.h; ++y)
            for (int x = 0; x < L.w; ++x)
            {
                bool any = false;
                for (int hd = 0; hd < NH; ++hd)
                    any = any || L.poseOk[L.id(x, y, hd)];
                relaxed.set(x, y, !any);
            }
        if (blockedCell(relaxed, gx, gy))
            return std::vector<double>(static_cast<std::size_t>(L.w) * L.h, INF);
        return naiveDijkstra(reversed(buildRef2D(relaxed, true)), gy * L.w + gx);
    }

    /** Checks A* with every heuristic on one SE(2) world against the reference lattice. */
    void checkWorldSE2(const OccupancyGrid &g, std::uint64_t seed, int numGoals, int numAdmissibilityGoals,
                       const std::string &what)
    {
        using namespace avin::search;
        SCOPED_TRACE(what);
        const RefLattice L = buildRefLattice(g);
        std::vector<int> valid;
        for (int i = 0; i < static_cast<int>(L.poseOk.size()); ++i)
            if (L.poseOk[i])
                valid.push_back(i);
        ASSERT_GE(valid.size(), 2u) << "world too crowded for the footprint";

        const SE2LatticeEnvironment env(g, centauroGeometry());
        ASSERT_EQ(env.numStates(), L.w * L.h * NH);
        // Validity of every pose and of every motion from a valid pose.
        for (int y = 0; y < L.h; ++y)
            for (int x = 0; x < L.w; ++x)
                for (int hd = 0; hd < NH; ++hd)
                {
                    const int r = L.id(x, y, hd);
                    ASSERT_EQ(env.poseValid(x, y, hd), L.poseOk[r] != 0) << "pose (" << x << ", " << y << ", " << hd << ")";
                    if (!L.poseOk[r])
                        continue;
                    for (int m = 0; m < NM; ++m)
                    {
                        const RefMotion &mo = refTables().motions[m];
                        bool want = false;
                        for (const auto &e : L.graph.out[r])
                            want = want || e.to == L.id(x + mo.dx, y + mo.dy, (hd + mo.dh + NH) % NH);
                        ASSERT_EQ(env.motionValid(x, y, hd, m), want)
                            << "motion " << m << " from (" << x << ", " << y << ", " << hd << ")";
                    }
                }
        // anyHeadingFreeGrid: the relaxed 2D space.
        {
            const OccupancyGrid any = env.anyHeadingFreeGrid();
            for (int y = 0; y < L.h; ++y)
                for (int x = 0; x < L.w; ++x)
                {
                    bool ok = false;
                    for (int hd = 0; hd < NH; ++hd)
                        ok = ok || L.poseOk[L.id(x, y, hd)];
                    ASSERT_EQ(any.isFree(x, y), ok) << "anyHeadingFreeGrid at (" << x << ", " << y << ")";
                }
        }

        // Start: the map centre with a random valid heading, else any valid pose.
        Rng rng(seed);
        int start = -1;
        {
            std::vector<int> centre;
            for (int hd = 0; hd < NH; ++hd)
                if (L.poseOk[L.id(L.w / 2, L.h / 2, hd)])
                    centre.push_back(L.id(L.w / 2, L.h / 2, hd));
            const auto &pool = centre.empty() ? valid : centre;
            start = pool[rng.uniformInt(0, static_cast<std::int64_t>(pool.size()))];
        }
        const int sStart = env.stateId(L.x(start), L.y(start), L.heading(start));
        const std::vector<double> refFrom = naiveDijkstra(L.graph, start);

        AStar<SE2LatticeEnvironment> astar(env);
        astar.dijkstra(sStart);
        for (int r = 0; r < static_cast<int>(refFrom.size()); ++r)
        {
            const int s = env.stateId(L.x(r), L.y(r), L.heading(r));
            ASSERT_TRUE(sameCost(astar.cost(s), refFrom[r]))
                << "dijkstra cost at (" << L.x(r) << ", " << L.y(r) << ", " << L.heading(r) << "): " << astar.cost(s)
                << " vs reference " << refFrom[r];
        }

        for (int k = 0; k < numGoals; ++k)
        {
            // Mostly valid goal poses (some unreachable); every fourth goal is arbitrary (often invalid).
            const int goal = (k % 4 == 3) ? static_cast<int>(rng.uniformInt(0, static_cast<std::int64_t>(L.poseOk.size())))
                                          : valid[rng.uniformInt(0, static_cast<std::int64_t>(valid.size()))];
            const int gx = L.x(goal), gy = L.y(goal), gh = L.heading(goal);
            const int sGoal = env.stateId(gx, gy, gh);
            const double want = refFrom[goal];
            const bool admissibility = k < numAdmissibilityGoals;
            std::vector<double> ctg, relaxed, footprint;
            if (admissibility)
            {
                ctg = naiveDijkstra(reversed(L.graph), goal);
                relaxed = refRelaxedField(L, gx, gy);
                footprint = refFootprintField(L, gx, gy);
            }
            for (const auto kind : ALL_KINDS)
                for (const auto evaluation : {SE2Heuristic::Evaluation::Complete, SE2Heuristic::Evaluation::Lazy})
            {
                const bool lazy = evaluation == SE2Heuristic::Evaluation::Lazy;
                if (lazy && !SE2Heuristic::hasField(kind))
                    continue;
                SCOPED_TRACE(std::string("heuristic ") + SE2Heuristic::name(kind) + (lazy ? " (lazy)" : "") + " goal (" +
                             std::to_string(gx) + ", " + std::to_string(gy) + ", " + std::to_string(gh) + ")");
                const SE2Heuristic h(env, gx, gy, gh, kind, {}, evaluation, sStart);
                const auto r = astar.solve(sStart, sGoal, h);
                ASSERT_EQ(r.found, want != INF) << "reference cost " << want;
                ASSERT_TRUE(sameCost(r.cost, want)) << r.cost << " vs reference " << want;
                if (r.found)
                {
                    const auto path = toRefSE2(env, L, r.path);
                    EXPECT_EQ(path.front(), start);
                    EXPECT_EQ(path.back(), goal);
                    EXPECT_NEAR(refPathCost(L.graph, path), r.cost, COST_TOL);
                }
                else
                {
                    EXPECT_TRUE(r.path.empty());
                }
                if (!admissibility)
                    continue;
                // Admissible: h <= true cost-to-go; consistent: h(u) <= c(u, v) + h(v); h(goal) = 0.
                for (int u = 0; u < static_cast<int>(ctg.size()); ++u)
                {
                    if (!L.poseOk[u])
                        continue;
                    const double hu = h(env.stateId(L.x(u), L.y(u), L.heading(u)));
                    if (ctg[u] != INF)
                    {
                        ASSERT_LE(hu, ctg[u] + COST_TOL) << "inadmissible at ref state " << u;
                    }
                    for (const auto &e : L.graph.out[u])
                    {
                        const double hv = h(env.stateId(L.x(e.to), L.y(e.to), L.heading(e.to)));
                        ASSERT_TRUE(hu == INF ? hv == INF : hu <= e.cost + hv + COST_TOL)
                            << "inconsistent on edge " << u << " -> " << e.to << ": " << hu << " > " << e.cost
                            << " + " << hv;
                    }
                }
                if (L.poseOk[goal])
                {
                    EXPECT_EQ(h(sGoal), 0.0);
                }
                if (SE2Heuristic::hasField(kind))
                {
                    const bool fp = kind == SE2Heuristic::Kind::Footprint2D || kind == SE2Heuristic::Kind::Footprint2DTurn;
                    const std::vector<double> &want2D = fp ? footprint : relaxed;
                    ASSERT_EQ(h.field().size(), want2D.size());
                    for (std::size_t c = 0; c < want2D.size(); ++c)
                    {
                        ASSERT_TRUE(sameCost(h.field()[c], want2D[c])) << "2D field at cell " << c;
                        // The footprint-aware relaxation is never weaker than the any-heading one.
                        if (fp)
                        {
                            ASSERT_GE(want2D[c] + COST_TOL, relaxed[c]) << "footprint field below relaxed at " << c;
                        }
                    }
                }
            }
        }
    }

    /** Builds a grid from ASCII art (rows top first, '#' occupied) without OccupancyGrid::fromAscii. */
    OccupancyGrid art(const std::vector<std::string> &rows)
    {
        OccupancyGrid g(static_cast<int>(rows.front().size()), static_cast<int>(rows.size()));
        for (int r = 0; r < g.height(); ++r)
            for (int c = 0; c < g.width(); ++c)
                g.set(c, g.height() - 1 - r, rows[r][c] == '#');
        return g;
    }

    double solve2D(const OccupancyGrid &g, bool cut, int sx, int sy, int gx, int gy)
    {
        using namespace avin::search;
        const Grid2DEnvironment env(g, cut);
        AStar<Grid2DEnvironment> astar(env);
        const auto r = astar.solve(env.stateId(sx, sy), env.stateId(gx, gy), OctileHeuristic2D{&env, gx, gy});
        // The reference must agree with every hand-computed value too.
        const double ref = naiveDijkstra(buildRef2D(g, cut), sy * g.width() + sx)[gy * g.width() + gx];
        EXPECT_TRUE(sameCost(r.cost, ref)) << r.cost << " vs reference " << ref;
        EXPECT_EQ(r.found, r.cost != INF);
        return r.cost;
    }
}  // namespace

// ====================================================================================================
// Hand-computed cases
// ====================================================================================================

TEST(SearchReferenceHand, OctileDistance)
{
    EXPECT_DOUBLE_EQ(avin::search::octileDistance(3, 1), 2.0 + SQRT2);
    EXPECT_DOUBLE_EQ(avin::search::octileDistance(-2, 5), 3.0 + 2.0 * SQRT2);
    EXPECT_DOUBLE_EQ(avin::search::octileDistance(0, 0), 0.0);
}

TEST(SearchReferenceHand, ThreeByThreeWithCentreWall)
{
    // Without corner cutting every diagonal touches the centre wall: 4 straight moves around it.
    // With corner cutting: 1 + sqrt 2 + 1.
    const auto g = art({"...", ".#.", "..."});
    EXPECT_NEAR(solve2D(g, false, 0, 0, 2, 2), 4.0, COST_TOL);
    EXPECT_NEAR(solve2D(g, true, 0, 0, 2, 2), 2.0 + SQRT2, COST_TOL);
    EXPECT_NEAR(solve2D(g, false, 0, 1, 2, 1), 4.0, COST_TOL);
    EXPECT_NEAR(solve2D(g, true, 0, 1, 2, 1), 2.0 * SQRT2, COST_TOL);
    EXPECT_NEAR(solve2D(g, false, 0, 0, 0, 0), 0.0, COST_TOL);
}

TEST(SearchReferenceHand, DiagonalSqueezeBetweenTwoObstacles)
{
    // Free cells (1, 0) and (0, 1) touch only at a corner between two obstacles.
    const auto g = art({".#", "#."});
    EXPECT_EQ(solve2D(g, false, 1, 0, 0, 1), INF);
    EXPECT_NEAR(solve2D(g, true, 1, 0, 0, 1), SQRT2, COST_TOL);
}

TEST(SearchReferenceHand, WallWithGapAndEmptyGrid)
{
    // A wall across the map with one gap at the right end: 7 x 5 map.
    const auto g = art({".......",  //
                        ".......",  //
                        "######.",  //
                        ".......",  //
                        "......."});
    // (0, 0) -> (0, 4): right to x = 5 (diagonals where possible), through the gap at (6, 2), back.
    // Without corner cutting: (0,0) -> (5,1) = 4 + sqrt 2, (5,1) -> (6,1) 1, (6,1)->(6,2)->(6,3) 2,
    // (6,3) -> (5,4) sqrt 2, -> (0,4) 5.  Total 12 + 2 sqrt 2.
    EXPECT_NEAR(solve2D(g, false, 0, 0, 0, 4), 12.0 + 2.0 * SQRT2, COST_TOL);
    // With corner cutting (5,1) -> (6,2) -> (5,3) are diagonals: (0,0)->(5,1) 4 + sqrt 2, two diagonals,
    // (5,3)->(0,4) 4 + sqrt 2.  Total 8 + 4 sqrt 2.
    EXPECT_NEAR(solve2D(g, true, 0, 0, 0, 4), 8.0 + 4.0 * SQRT2, COST_TOL);
    // Empty grid: the octile distance, both ways.
    const OccupancyGrid empty(9, 6);
    EXPECT_NEAR(solve2D(empty, false, 0, 0, 8, 5), 3.0 + 5.0 * SQRT2, COST_TOL);
    EXPECT_NEAR(solve2D(empty, false, 8, 5, 0, 0), 3.0 + 5.0 * SQRT2, COST_TOL);
}

TEST(SearchReferenceHand, UnreachableGoals2D)
{
    using namespace avin::search;
    // The goal (6, 1) is walled in (all eight neighbours blocked or outside); (3, 2) is an obstacle.
    const auto g = art({".......",  //
                        "...#.##",  //
                        ".....#.",  //
                        ".....##"});
    for (bool cut : {false, true})
    {
        const Grid2DEnvironment env(g, cut);
        AStar<Grid2DEnvironment> astar(env);
        for (auto [gx, gy] : {std::pair{6, 1}, {3, 2}})
        {
            const auto r = astar.solve(env.stateId(0, 0), env.stateId(gx, gy), OctileHeuristic2D{&env, gx, gy});
            EXPECT_FALSE(r.found) << gx << ", " << gy;
            EXPECT_EQ(r.cost, INF);
            EXPECT_TRUE(r.path.empty());
        }
        const auto field = costToGoField2D(env, 6, 1);
        EXPECT_EQ(field[env.stateId(0, 0)], INF);
        EXPECT_EQ(field[env.stateId(6, 1)], 0.0);
    }
}

// ====================================================================================================
// 2D: random maps and mazes against the reference
// ====================================================================================================

TEST(SearchReference2D, RandomRectangles16And32)
{
    using namespace avin::grid;
    for (int size : {16, 32})
        for (std::uint64_t seed = 1; seed <= 12; ++seed)
        {
            const OccupancyGrid g = generateRandomRectangles(size, RandomRectanglesParams::gridWorld(size), seed);
            for (bool cut : {false, true})
                checkMap2D(g, cut, seed * 31 + size, 10,
                           "random " + std::to_string(size) + "x" + std::to_string(size) + " seed " + std::to_string(seed));
        }
}

TEST(SearchReference2D, DenseRandomMapsWithManyUnreachableGoals)
{
    using namespace avin::grid;
    RandomRectanglesParams p;
    p.minObstacles = 60;
    p.maxObstacles = 90;
    p.minSide = 1;
    p.maxSide = 3;
    for (std::uint64_t seed = 1; seed <= 8; ++seed)
    {
        const OccupancyGrid g = generateRandomRectangles(16, p, 1000 + seed);
        for (bool cut : {false, true})
            checkMap2D(g, cut, seed, 12, "dense 16x16 seed " + std::to_string(seed));
    }
}

TEST(SearchReference2D, Mazes)
{
    using namespace avin::grid;
    for (auto [size, corridor] : {std::pair{16, 1}, {32, 1}, {32, 2}, {31, 3}})
        for (std::uint64_t seed = 1; seed <= 3; ++seed)
        {
            const OccupancyGrid g = generateMaze(size, corridor, seed);
            for (bool cut : {false, true})
                checkMap2D(g, cut, seed, 8,
                           "maze " + std::to_string(size) + " corridor " + std::to_string(corridor) + " seed " +
                               std::to_string(seed));
        }
}

// ====================================================================================================
// MovingAI: a hand-written .map / .scen with hand-computed optimal lengths (octile, no corner cutting)
// ====================================================================================================

TEST(SearchReferenceMovingAI, HandWrittenMapAndScenario)
{
    using namespace avin::grid;
    using namespace avin::search;
    // MovingAI rows count from the top: (x, y) = (column, row from the top).
    const std::string mapText =
        "type octile\n"
        "height 4\n"
        "width 5\n"
        "map\n"
        ".....\n"
        ".@@..\n"
        ".@...\n"
        ".....\n";
    // Hand-computed optimal lengths (diagonals need both orthogonal neighbours free):
    //  (0,0)->(4,0): 4 straight.
    //  (0,3)->(2,2): (1,3)->(2,2) is cut by '@' (1,2): 3 straight moves.
    //  (0,1)->(3,1): up to row 0, right to (3,0) (the diagonal (2,0)->(3,1) is cut by (2,1)), down: 5.
    //  (4,3)->(2,2): diagonal to (3,2), then left: 1 + sqrt 2.
    //  (0,0)->(4,3): (3,0) in 3, down to (3,1), diagonal to (4,2), down: 5 + sqrt 2.
    const std::string scenText =
        "version 1\n"
        "0\ttiny.map\t5\t4\t0\t0\t4\t0\t4\n"
        "0\ttiny.map\t5\t4\t0\t3\t2\t2\t3\n"
        "1\ttiny.map\t5\t4\t0\t1\t3\t1\t5\n"
        "1\ttiny.map\t5\t4\t4\t3\t2\t2\t2.4142135623730949\n"
        "2\ttiny.map\t5\t4\t0\t0\t4\t3\t6.4142135623730949\n";
    const std::string dir = ::testing::TempDir();
    const std::string mapPath = dir + "/avin_reference_tiny.map", scenPath = dir + "/avin_reference_tiny.map.scen";
    {
        std::ofstream(mapPath) << mapText;
        std::ofstream(scenPath) << scenText;
    }
    const OccupancyGrid g = loadMovingAIMap(mapPath);
    const auto scen = loadMovingAIScen(scenPath);
    ASSERT_EQ(g.width(), 5);
    ASSERT_EQ(g.height(), 4);
    // MovingAI (1, 1) is '@' -> our cell (1, 2); MovingAI (2, 2) is '.' -> our cell (2, 1).
    EXPECT_TRUE(g.occupied(1, 2));
    EXPECT_TRUE(g.occupied(1, 1));
    EXPECT_FALSE(g.occupied(2, 1));
    ASSERT_EQ(scen.size(), 5u);
    const Grid2DEnvironment env(g, /*allowCornerCutting=*/false);
    AStar<Grid2DEnvironment> astar(env);
    const RefGraph ref = buildRef2D(g, false);
    for (const auto &e : scen)
    {
        EXPECT_EQ(e.map, "tiny.map");
        EXPECT_EQ(e.mapWidth, 5);
        EXPECT_EQ(e.mapHeight, 4);
        int sx, sy, gx, gy;
        e.startCell(sx, sy);
        e.goalCell(gx, gy);
        SCOPED_TRACE("MovingAI (" + std::to_string(e.startX) + ", " + std::to_string(e.startY) + ") -> (" +
                     std::to_string(e.goalX) + ", " + std::to_string(e.goalY) + ")");
        const auto r = astar.solve(env.stateId(sx, sy), env.stateId(gx, gy), OctileHeuristic2D{&env, gx, gy});
        ASSERT_TRUE(r.found);
        EXPECT_NEAR(r.cost, e.optimalLength, COST_TOL);
        EXPECT_NEAR(naiveDijkstra(ref, sy * 5 + sx)[gy * 5 + gx], e.optimalLength, COST_TOL);
        EXPECT_NEAR(refPathCost(ref, toRef2D(env, r.path)), e.optimalLength, COST_TOL);
    }
}

// ====================================================================================================
// SE(2) lattice
// ====================================================================================================

TEST(SearchReferenceSE2, GeometryTablesMatchIndependentRasterisation)
{
    using namespace avin::search;
    const auto fp = avin::grid::Footprint::centauro();
    ASSERT_EQ(fp.wheels().size(), CENTAURO.size());
    for (std::size_t i = 0; i < CENTAURO.size(); ++i)
    {
        EXPECT_DOUBLE_EQ(fp.wheels()[i].x, CENTAURO[i].x);
        EXPECT_DOUBLE_EQ(fp.wheels()[i].y, CENTAURO[i].y);
        EXPECT_DOUBLE_EQ(fp.wheels()[i].yaw, CENTAURO[i].yaw);
        EXPECT_DOUBLE_EQ(fp.wheels()[i].length, CENTAURO[i].length);
        EXPECT_DOUBLE_EQ(fp.wheels()[i].width, CENTAURO[i].width);
    }
    const SE2LatticeGeometry &geom = *centauroGeometry();
    const RefTables &t = refTables();
    ASSERT_EQ(geom.numHeadings(), NH);
    // sqrt(0.4^2 + 0.4^2) / 0.2 * 2 pi / 16 = sqrt 8 * pi / 8.
    EXPECT_NEAR(geom.turnCost(), std::sqrt(8.0) * M_PI / 8.0, 1e-12);
    EXPECT_NEAR(geom.turnCost(), 1.1107207345395915, 1e-12);
    for (int m = 0; m < NM; ++m)
    {
        EXPECT_EQ(geom.motions()[m].dx, t.motions[m].dx) << m;
        EXPECT_EQ(geom.motions()[m].dy, t.motions[m].dy) << m;
        EXPECT_EQ(geom.motions()[m].dHeading, t.motions[m].dh) << m;
        EXPECT_NEAR(geom.motions()[m].cost, t.motions[m].cost, 1e-12) << m;
    }
    int reach = 0;
    for (int h = 0; h < NH; ++h)
    {
        CellSet pose;
        for (const auto &c : geom.poseCells(h))
            pose.emplace_back(c.dx, c.dy);
        normalise(pose);
        EXPECT_EQ(pose, t.pose[h]) << "pose cells, heading " << h;
        EXPECT_EQ(t.pose[h].size(), 4u) << "each 0.15-cell wheel box lies inside one cell, heading " << h;
        for (int m = 0; m < NM; ++m)
        {
            CellSet swept;
            for (const auto &c : geom.sweptCells(h, m))
                swept.emplace_back(c.dx, c.dy);
            normalise(swept);
            EXPECT_EQ(swept, t.swept[h][m]) << "swept cells, heading " << h << " motion " << m;
            for (const auto &c : t.swept[h][m])
                reach = std::max({reach, std::abs(c.first), std::abs(c.second)});
        }
    }
    EXPECT_EQ(geom.reachCells(), reach);
    // Denser sampling of the same motion only adds cells (sanity check of the reference itself).
    const RefTables fine = buildRefTables(4);
    for (int h = 0; h < NH; ++h)
        for (int m = 0; m < NM; ++m)
            EXPECT_TRUE(std::includes(fine.swept[h][m].begin(), fine.swept[h][m].end(), t.swept[h][m].begin(),
                                      t.swept[h][m].end()));
}

TEST(SearchReferenceSE2, HandComputedCosts)
{
    using namespace avin::search;
    const double turn = std::sqrt(8.0) * M_PI / 8.0;
    OccupancyGrid empty(16, 16);
    const SE2LatticeEnvironment env(empty, centauroGeometry());
    AStar<SE2LatticeEnvironment> astar(env);
    struct Case
    {
        int x, y, h;
        double cost;
    };
    // From (8, 8, 0) on an empty map translations and turns commute: octile + turns.
    for (const Case c : {Case{8, 8, 8, 8 * turn}, Case{8, 8, 15, turn}, Case{8, 8, 1, turn}, Case{11, 8, 0, 3.0},
                         Case{10, 10, 0, 2 * SQRT2}, Case{10, 9, 2, 1 + SQRT2 + 2 * turn},
                         Case{6, 7, 13, 1 + SQRT2 + 3 * turn}})
        for (const auto kind : ALL_KINDS)
        {
            const SE2Heuristic h(env, c.x, c.y, c.h, kind);
            const auto r = astar.solve(env.stateId(8, 8, 0), env.stateId(c.x, c.y, c.h), h);
            ASSERT_TRUE(r.found);
            EXPECT_NEAR(r.cost, c.cost, COST_TOL) << SE2Heuristic::name(kind) << " to (" << c.x << ", " << c.y << ", "
                                                  << c.h << ")";
        }

    // One occupied cell at offset (2, 2) from the base cell: at headings 0, 4, 8, 12 a wheel box (centre
    // 2 cells from the base centre along each axis) lies inside it. At heading 2 (45 degrees) the wheels
    // sit on the axes, 2.83 cells out, and at 1, 3, 15 they are rotated clear of it.
    OccupancyGrid one(16, 16);
    one.set(10, 10, true);
    const SE2LatticeEnvironment env1(one, centauroGeometry());
    for (int h : {0, 4, 8, 12})
        EXPECT_FALSE(env1.poseValid(8, 8, h)) << h;
    for (int h : {1, 2, 3, 15})
        EXPECT_TRUE(env1.poseValid(8, 8, h)) << h;
    EXPECT_TRUE(env1.poseValid(7, 8, 0));
    AStar<SE2LatticeEnvironment> astar1(env1);
    for (const auto kind : ALL_KINDS)
    {
        const SE2Heuristic h0(env1, 8, 8, 0, kind);
        EXPECT_FALSE(astar1.solve(env1.stateId(8, 8, 2), env1.stateId(8, 8, 0), h0).found);
        // Turning 45 -> 22.5 degrees keeps every wheel clear of the obstacle.
        const SE2Heuristic h1(env1, 8, 8, 1, kind);
        const auto r = astar1.solve(env1.stateId(8, 8, 2), env1.stateId(8, 8, 1), h1);
        ASSERT_TRUE(r.found);
        EXPECT_NEAR(r.cost, turn, COST_TOL);
        EXPECT_EQ(r.path.size(), 2u);
    }

    // A map too small for the footprint: no valid pose, nothing is found.
    OccupancyGrid tiny(4, 4);
    const SE2LatticeEnvironment envT(tiny, centauroGeometry());
    AStar<SE2LatticeEnvironment> astarT(envT);
    for (int h = 0; h < NH; ++h)
        EXPECT_FALSE(envT.poseValid(1, 1, h));
    EXPECT_FALSE(astarT.solve(envT.stateId(1, 1, 0), envT.stateId(2, 2, 0), ZeroHeuristic{}).found);
}

TEST(SearchReferenceSE2, RandomWorlds16)
{
    using namespace avin::grid;
    for (std::uint64_t seed = 1; seed <= 8; ++seed)
        checkWorldSE2(generateRandomRectangles(16, RandomRectanglesParams::se2World(16), seed), seed, 8, 2,
                      "se2 world 16x16 seed " + std::to_string(seed));
}

TEST(SearchReferenceSE2, RandomWorlds24)
{
    using namespace avin::grid;
    for (std::uint64_t seed = 1; seed <= 5; ++seed)
        checkWorldSE2(generateRandomRectangles(24, RandomRectanglesParams::se2World(24), 100 + seed), seed, 8, 1,
                      "se2 world 24x24 seed " + std::to_string(seed));
}

TEST(SearchReferenceSE2, DenseWorldsAndWideMaze)
{
    using namespace avin::grid;
    // Denser than the paper's SE(2) worlds, so that many poses and goals are blocked or cut off.
    RandomRectanglesParams p = RandomRectanglesParams::se2World(20);
    p.minObstacles = 12;
    p.maxObstacles = 20;
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
        checkWorldSE2(generateRandomRectangles(20, p, 500 + seed), seed, 8, 1, "dense se2 20x20 seed " + std::to_string(seed));
    checkWorldSE2(generateMaze(27, 6, 3), 3, 8, 1, "maze 27 corridor 6");
}
