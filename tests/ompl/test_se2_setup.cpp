// SE(2) problem setup: state space weights and bounds, FCL footprint checker vs the raster of the
// search layer, motion validation vs the lattice's swept cells.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <set>
#include <array>
#include <thread>

#include <ompl/base/spaces/SE2StateSpace.h>

#include "avin/grid/error.h"
#include "avin/grid/generators.h"
#include "avin/grid/map_io.h"
#include "avin/grid/random.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/search/se2_lattice.h"

using avin::planning::CellRect;
using avin::planning::FootprintProblem;
using avin::planning::FootprintWorldOptions;
using avin::planning::LatticeFrame;
namespace ob = ompl::base;

namespace
{
    avin::grid::OccupancyGrid randomSe2Map(std::uint64_t seed, double originX = -1.3, double originY = 2.7)
    {
        auto g = avin::grid::generateRandomRectangles(32, avin::grid::RandomRectanglesParams::se2World(32), seed);
        g.setFrame(0.2, originX, originY);
        return g;
    }

    /** Raster reference: base inside the map and every cell under a wheel free (outside = occupied). */
    bool rasterValid(const avin::grid::OccupancyGrid &g, const avin::grid::Footprint &fp, double x, double y,
                     double yaw)
    {
        const double cx = (x - g.originX()) / g.resolution(), cy = (y - g.originY()) / g.resolution();
        if (cx < 0 || cy < 0 || cx > g.width() || cy > g.height())
            return false;
        for (const auto &c : fp.coveredCells(cx, cy, yaw, g.resolution()))
            if (g.occupied(c.dx, c.dy))
                return false;
        return true;
    }

    /** True when a wheel box corner lies within @p tol [m] of a cell edge (ambiguous touching). */
    bool nearCellEdge(const avin::grid::OccupancyGrid &g, const avin::grid::Footprint &fp, double x, double y,
                      double yaw, double tol = 1e-6)
    {
        for (const auto &[px, py] : fp.corners(x, y, yaw))
        {
            const double u = (px - g.originX()) / g.resolution(), v = (py - g.originY()) / g.resolution();
            if (std::abs(u - std::round(u)) * g.resolution() < tol ||
                std::abs(v - std::round(v)) * g.resolution() < tol)
                return true;
        }
        return false;
    }
}  // namespace

TEST(OmplSE2Setup, DistanceIsLatticeCostInMetres)
{
    const auto fp = avin::grid::Footprint::centauro();
    FootprintProblem p(randomSe2Map(1), fp);
    const auto &space = p.stateSpace();
    ASSERT_EQ(space->getSubspaceCount(), 2u);
    EXPECT_DOUBLE_EQ(space->getSubspaceWeight(0), 1.0);
    EXPECT_DOUBLE_EQ(space->getSubspaceWeight(1), fp.wheelRadius());
    EXPECT_NEAR(fp.wheelRadius(), 0.566, 1e-3);

    const auto &geom = p.world()->geometry;
    const double res = p.frame().resolution();
    // Turn in place by one heading: the arc of the outermost wheel = the lattice turn cost in metres.
    const auto a = p.latticeState(10, 10, 3), b = p.latticeState(10, 10, 4);
    EXPECT_NEAR(space->distance(a.get(), b.get()), fp.wheelRadius() * 2 * M_PI / 16, 1e-12);
    EXPECT_NEAR(space->distance(a.get(), b.get()), geom->turnCost() * res, 1e-12);
    // Across the yaw wrap-around (heading 15 -> 0 is one step, not fifteen).
    const auto c = p.latticeState(10, 10, 15), d = p.latticeState(10, 10, 0);
    EXPECT_NEAR(space->distance(c.get(), d.get()), geom->turnCost() * res, 1e-12);
    // Straight and diagonal moves: 1 and sqrt(2) cells.
    const auto e = p.latticeState(11, 10, 3), f = p.latticeState(11, 11, 3);
    EXPECT_NEAR(space->distance(a.get(), e.get()), res, 1e-12);
    EXPECT_NEAR(space->distance(a.get(), f.get()), std::sqrt(2.0) * res, 1e-12);
    // Every lattice motion: distance == cost * resolution.
    for (int m = 0; m < avin::search::NUM_ACTIONS_SE2; ++m)
    {
        const auto &mo = geom->motions()[m];
        const auto to = p.latticeState(10 + mo.dx, 10 + mo.dy, 3 + mo.dHeading);
        EXPECT_NEAR(space->distance(a.get(), to.get()), mo.cost * res, 1e-12) << "motion " << m;
    }
}

TEST(OmplSE2Setup, BoundsResolutionAndResampling)
{
    const auto map = avin::grid::loadMapServer(AVIN_SOURCE_DIR "/maps/depot.yaml");
    ASSERT_NEAR(map.resolution(), 0.05, 1e-12);
    FootprintProblem p(map, avin::grid::Footprint::centauro(), FootprintWorldOptions{0.2});
    const auto &g = p.world()->grid;
    EXPECT_DOUBLE_EQ(g.resolution(), 0.2);
    EXPECT_EQ(g.width(), (map.width() + 3) / 4);
    EXPECT_EQ(g.height(), (map.height() + 3) / 4);
    EXPECT_EQ(g, map.resampled(0.2));
    const auto &b = p.stateSpace()->getBounds();
    EXPECT_DOUBLE_EQ(b.low[0], map.originX());
    EXPECT_DOUBLE_EQ(b.low[1], map.originY());
    EXPECT_NEAR(b.high[0], map.originX() + g.width() * 0.2, 1e-12);
    EXPECT_NEAR(b.high[1], map.originY() + g.height() * 0.2, 1e-12);
    // Finer than the map: refused.
    EXPECT_THROW(FootprintProblem(map, avin::grid::Footprint::centauro(), FootprintWorldOptions{0.01}),
                 avin::InputError);
    // The longest valid segments of both components are <= 1/4 cell of wheel travel.
    const auto &space = p.stateSpace();
    EXPECT_LE(space->getSubspace(0)->getLongestValidSegmentLength(), 0.25 * 0.2 + 1e-12);
    EXPECT_LE(space->getSubspace(1)->getLongestValidSegmentLength() * p.world()->wheelRadius(), 0.25 * 0.2 + 1e-12);
}

TEST(OmplSE2Setup, MergedRectanglesCoverOccupiedCellsExactly)
{
    for (std::uint64_t seed = 1; seed <= 20; ++seed)
    {
        const auto g =
            avin::grid::generateRandomRectangles(32, avin::grid::RandomRectanglesParams::gridWorld(32), seed);
        const auto rects = avin::planning::mergeOccupiedCells(g);
        std::vector<int> cover(g.width() * g.height(), 0);
        for (const auto &r : rects)
        {
            ASSERT_GT(r.w, 0);
            ASSERT_GT(r.h, 0);
            for (int y = r.y0; y < r.y0 + r.h; ++y)
                for (int x = r.x0; x < r.x0 + r.w; ++x)
                {
                    ASSERT_TRUE(g.inBounds(x, y));
                    ++cover[g.index(x, y)];
                }
        }
        for (int y = 0; y < g.height(); ++y)
            for (int x = 0; x < g.width(); ++x)
                ASSERT_EQ(cover[g.index(x, y)], g.occupied(x, y) ? 1 : 0) << "cell " << x << "," << y;
        EXPECT_LT(rects.size(), g.countOccupied() / 2) << "merging should at least halve the box count";
    }
    const auto art = avin::grid::OccupancyGrid::fromAscii("##..\n##.#\n...#\n", 1.0);
    const auto rects = avin::planning::mergeOccupiedCells(art);
    ASSERT_EQ(rects.size(), 2u);
    EXPECT_EQ(rects[0], (CellRect{3, 0, 1, 2}));
    EXPECT_EQ(rects[1], (CellRect{0, 1, 2, 2}));
}

TEST(OmplFclChecker, AgreesWithRasterOnRandomPoses)
{
    const auto fp = avin::grid::Footprint::centauro();
    avin::grid::Rng rng(12345);
    std::size_t lattice = 0, offLattice = 0, invalid = 0, rejected = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t seed = 1; seed <= 20; ++seed)
    {
        const auto map = randomSe2Map(seed);
        FootprintProblem p(map, fp);
        const auto &g = p.world()->grid;
        const auto &env = *p.world()->lattice;
        const auto &checker = *p.validityChecker();
        const LatticeFrame &f = p.frame();
        auto s = p.state(0, 0, 0);
        // Lattice poses: the lattice's own pose check.
        for (int i = 0; i < 2600; ++i)
        {
            const int ix = static_cast<int>(rng.uniformInt(0, g.width()));
            const int iy = static_cast<int>(rng.uniformInt(0, g.height()));
            const int h = static_cast<int>(rng.uniformInt(0, 16));
            f.toState({ix, iy, h}, s.get());
            if (nearCellEdge(g, fp, s->getX(), s->getY(), s->getYaw()))
            {
                ++rejected;
                continue;
            }
            const bool ref = env.poseValid(ix, iy, h);
            ASSERT_EQ(checker.isValid(s.get()), ref) << "seed " << seed << " pose " << ix << "," << iy << "," << h;
            invalid += !ref;
            ++lattice;
        }
        // Off-lattice poses, a margin beyond the map included: Footprint::coveredCells against the map.
        for (int i = 0; i < 2600; ++i)
        {
            const double x = f.minX() - 0.5 + rng.uniform01() * (f.maxX() - f.minX() + 1.0);
            const double y = f.minY() - 0.5 + rng.uniform01() * (f.maxY() - f.minY() + 1.0);
            const double yaw = -M_PI + rng.uniform01() * 2 * M_PI;
            if (nearCellEdge(g, fp, x, y, yaw))
            {
                ++rejected;
                continue;
            }
            LatticeFrame::writeSE2(s.get(), x, y, yaw);
            const bool ref = rasterValid(g, fp, x, y, yaw);
            ASSERT_EQ(checker.isValid(s.get()), ref) << "seed " << seed << " pose " << x << "," << y << "," << yaw;
            invalid += !ref;
            ++offLattice;
        }
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t total = lattice + offLattice;
    std::printf(
        "[ FCL vs raster ] %zu poses (%zu lattice, %zu off-lattice), %zu invalid, %zu rejected near edges, "
        "%.2f s\n",
        total, lattice, offLattice, invalid, rejected, secs);
    EXPECT_GE(total, 100000u);
    EXPECT_GT(invalid, total / 10) << "too few collisions for a meaningful comparison";
    EXPECT_LT(invalid, total * 9 / 10);
}

TEST(OmplFclChecker, ClearanceAgainstObstaclesAndBorder)
{
    const auto fp = avin::grid::Footprint::centauro();
    avin::grid::OccupancyGrid g(32, 32, 0.2, 0.0, 0.0);
    FootprintProblem empty(g, fp);
    // Centre of the map, heading 0: outer wheel edge at 3.2 + 0.4 + 0.015; border at 6.4.
    const auto s = empty.state(3.2, 3.2, 0.0);
    EXPECT_NEAR(empty.validityChecker()->clearance(s.get()), 6.4 - 3.615, 1e-6);
    // One occupied cell [4.0, 4.2] x [3.0, 3.2]: the wheel at (3.6, 2.8) has its corner (3.615, 2.815)
    // nearest to the cell corner (4.0, 3.0).
    g.set(20, 15, true);
    FootprintProblem one(g, fp);
    const auto s2 = one.state(3.2, 3.2, 0.0);
    EXPECT_NEAR(one.validityChecker()->clearance(s2.get()), std::hypot(4.0 - 3.615, 3.0 - 2.815), 1e-5);
    EXPECT_TRUE(one.validityChecker()->isValid(s2.get()));
    // Put a wheel into the cell: invalid, clearance 0.
    const auto s3 = one.state(3.7, 2.7, 0.0);
    EXPECT_FALSE(one.validityChecker()->isValid(s3.get()));
    EXPECT_EQ(one.validityChecker()->clearance(s3.get()), 0.0);
    // Out of the map.
    const auto s4 = one.state(0.3, 3.2, 0.0);
    EXPECT_FALSE(one.validityChecker()->isValid(s4.get()));
}

TEST(OmplFclChecker, ThreadSafeQueries)
{
    const auto fp = avin::grid::Footprint::centauro();
    FootprintProblem p(randomSe2Map(7), fp);
    const auto &checker = *p.validityChecker();
    avin::grid::Rng rng(99);
    std::vector<std::array<double, 3>> poses(4000);
    for (auto &q : poses)
        q = {-1.3 + rng.uniform01() * 6.4, 2.7 + rng.uniform01() * 6.4, -M_PI + rng.uniform01() * 2 * M_PI};
    std::vector<char> ref(poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i)
        ref[i] = checker.isValidPose(poses[i][0], poses[i][1], poses[i][2]);
    std::vector<std::vector<char>> out(4, std::vector<char>(poses.size()));
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back(
            [&, t]
            {
                for (std::size_t i = 0; i < poses.size(); ++i)
                    out[t][i] = checker.isValidPose(poses[i][0], poses[i][1], poses[i][2]) &&
                                checker.clearancePose(poses[i][0], poses[i][1], poses[i][2]) >= 0.0;
            });
    for (auto &th : threads)
        th.join();
    for (int t = 0; t < 4; ++t)
        EXPECT_EQ(out[t], ref) << "thread " << t;
}

TEST(OmplMotionValidator, AgreesWithLatticeMotions)
{
    // Every lattice motion from random poses: the lattice's swept-cell check and checkMotion (FCL at
    // the same poses) agree; a lattice-valid motion must never be rejected.
    const auto fp = avin::grid::Footprint::centauro();
    avin::grid::Rng rng(4242);
    std::size_t checked = 0, invalid = 0, disagreeRasterStricter = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed)
    {
        FootprintProblem p(randomSe2Map(seed), fp);
        const auto &env = *p.world()->lattice;
        const auto &si = p.spaceInformation();
        const auto &geom = *p.world()->geometry;
        for (int i = 0; i < 600; ++i)
        {
            const int ix = static_cast<int>(rng.uniformInt(1, env.width() - 1));
            const int iy = static_cast<int>(rng.uniformInt(1, env.height() - 1));
            const int h = static_cast<int>(rng.uniformInt(0, 16));
            if (!env.poseValid(ix, iy, h))
                continue;
            const auto a = p.latticeState(ix, iy, h);
            for (int m = 0; m < avin::search::NUM_ACTIONS_SE2; ++m)
            {
                const auto &mo = geom.motions()[m];
                const auto b = p.latticeState(ix + mo.dx, iy + mo.dy, h + mo.dHeading);
                const bool lat = env.motionValid(ix, iy, h, m);
                const bool fcl = si->checkMotion(a.get(), b.get());
                ASSERT_TRUE(!lat || fcl) << "lattice-valid motion rejected: seed " << seed << " pose " << ix << ","
                                         << iy << "," << h << " motion " << m;
                disagreeRasterStricter += lat != fcl;
                invalid += !lat;
                ++checked;
            }
        }
    }
    std::printf("[ motions ] %zu lattice motions, %zu invalid, %zu where only the raster rejects\n", checked, invalid,
                disagreeRasterStricter);
    EXPECT_GT(checked, 10000u);
    EXPECT_GT(invalid, checked / 20);
    EXPECT_EQ(disagreeRasterStricter, 0u);
}

TEST(OmplMotionValidator, StepCountFollowsWheelTravel)
{
    const auto fp = avin::grid::Footprint::centauro();
    FootprintProblem p(avin::grid::OccupancyGrid(32, 32, 0.2), fp);
    const auto &mv = *p.motionValidator();
    const auto a = p.latticeState(10, 10, 0);
    EXPECT_EQ(mv.stepCount(a.get(), p.latticeState(11, 10, 0).get()), 4u);   // 1 cell / 0.25
    EXPECT_EQ(mv.stepCount(a.get(), p.latticeState(11, 11, 0).get()), 6u);   // ceil(sqrt 2 / 0.25)
    EXPECT_EQ(mv.stepCount(a.get(), p.latticeState(10, 10, 1).get()), 5u);   // ceil(1.1107 / 0.25)
    EXPECT_EQ(mv.stepCount(a.get(), p.latticeState(10, 10, 15).get()), 5u);  // the short way round
    EXPECT_EQ(mv.stepCount(a.get(), p.latticeState(20, 10, 0).get()), 40u);  // 10 cells
    EXPECT_EQ(mv.stepCount(a.get(), p.latticeState(12, 10, 8).get()), 36u);  // max(8, ceil(8 * 1.1107 / 0.25))
    // lastValid variant: stops before the obstacle.
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    g.set(20, 12, true);  // the (+0.4, +0.4) wheel of a base at row 10 runs along row 12
    FootprintProblem q(g, fp);
    const auto s = q.latticeState(10, 10, 0), t = q.latticeState(25, 10, 0);
    std::pair<ob::State *, double> last{q.spaceInformation()->allocState(), -1.0};
    EXPECT_FALSE(q.spaceInformation()->checkMotion(s.get(), t.get(), last));
    EXPECT_GT(last.second, 0.0);
    EXPECT_LT(last.second, 1.0);
    EXPECT_TRUE(q.spaceInformation()->isValid(last.first));
    const double xLast = last.first->as<ob::SE2StateSpace::StateType>()->getX();
    EXPECT_LT(xLast + 0.4 + 0.015, 4.0 + 1e-9);        // the wheel has not entered the cell
    EXPECT_GT(xLast + 0.4 + 0.015, 4.0 - 0.25 * 0.2);  // ... and stopped within one step of it
    q.spaceInformation()->freeState(last.first);
}
