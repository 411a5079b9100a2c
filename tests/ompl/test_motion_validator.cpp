// The swept-area motion validator (FootprintMotionValidator): a corner clip that pose sampling at
// 1/4 cell misses, random motions against a dense reference (FCL at <= 1 mm of wheel-box travel),
// lastValid, thread safety, and the lattice's sampled swept cells against the continuous sweep.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include <ompl/base/spaces/SE2StateSpace.h>

#include "avin/grid/generators.h"
#include "avin/grid/random.h"
#include "avin/ompl/footprint_problem.h"
#include "avin/search/se2_lattice.h"

using avin::planning::FootprintMotionValidator;
using avin::planning::FootprintProblem;
using avin::planning::FootprintWorld;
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

    double yawTravel(const ob::State *a, const ob::State *b)
    {
        return std::abs(std::remainder(a->as<ob::SE2StateSpace::StateType>()->getYaw() -
                                           b->as<ob::SE2StateSpace::StateType>()->getYaw(),
                                       2.0 * M_PI));
    }
    double baseTravel(const ob::State *a, const ob::State *b)
    {
        const auto *sa = a->as<ob::SE2StateSpace::StateType>();
        const auto *sb = b->as<ob::SE2StateSpace::StateType>();
        return std::hypot(sb->getX() - sa->getX(), sb->getY() - sa->getY());
    }

    /** Reference: the FCL checker at every pose of s1 -> s2 (StateSpace::interpolate) with at most
     *  @p step [m] of travel of any wheel-box point between poses (translation + arc at the reach). */
    bool denseValid(const FootprintProblem &p, const ob::State *s1, const ob::State *s2, double step = 0.001)
    {
        const auto &si = p.spaceInformation();
        const double travel = baseTravel(s1, s2) + p.world()->footprint.reach() * yawTravel(s1, s2);
        const auto n = static_cast<unsigned>(std::max(1.0, std::ceil(travel / step)));
        ob::State *tmp = si->allocState();
        bool ok = true;
        for (unsigned k = 0; k <= n && ok; ++k)
        {
            si->getStateSpace()->interpolate(s1, s2, static_cast<double>(k) / n, tmp);
            ok = p.validityChecker()->isValid(tmp);
        }
        si->freeState(tmp);
        return ok;
    }

    /** The previous validator: FCL at the stepCount poses (<= 1/4 cell of wheel travel apart). */
    bool sampledValid(const FootprintProblem &p, const ob::State *s1, const ob::State *s2)
    {
        const auto &si = p.spaceInformation();
        const unsigned n = p.motionValidator()->stepCount(s1, s2);
        ob::State *tmp = si->allocState();
        bool ok = true;
        for (unsigned k = 1; k <= n && ok; ++k)
        {
            si->getStateSpace()->interpolate(s1, s2, static_cast<double>(k) / n, tmp);
            ok = si->isValid(tmp);
        }
        si->freeState(tmp);
        return ok;
    }

    /** Cells under the footprint along a lattice motion, sampled densely (a subset of the true sweep). */
    std::set<std::pair<int, int>> denseSweptCells(const avin::search::SE2LatticeGeometry &geom, int h, int m,
                                                  int samples)
    {
        std::set<std::pair<int, int>> out;
        const auto &mo = geom.motions()[m];
        const double dTheta = 2.0 * M_PI / geom.numHeadings();
        for (int i = 0; i <= samples; ++i)
        {
            const double t = static_cast<double>(i) / samples;
            for (const auto &c : geom.footprint().coveredCells(0.5 + t * mo.dx, 0.5 + t * mo.dy,
                                                                geom.headingAngle(h) + t * mo.dHeading * dTheta,
                                                                geom.resolution()))
                out.insert({c.dx, c.dy});
        }
        return out;
    }

    struct LatticeSweepReport
    {
        std::size_t motions{0};
        std::size_t latticeMisses{0};       // cells of the dense sweep not in the lattice's swept cells
        std::size_t validatorExtra{0};      // cells the validator rejects beyond the dense sweep
        std::size_t validatorMisses{0};     // cells of the dense sweep the validator accepts (must be 0)
        int missH{-1}, missM{-1}, missDx{0}, missDy{0};
    };

    /** For every lattice motion from a pose at cell (C, C): which single occupied cell near it makes
     *  (a) the dense sweep, (b) the lattice (SE2LatticeEnvironment::motionValid), (c) the validator reject. */
    LatticeSweepReport compareLatticeSweeps(const avin::grid::Footprint &fp, const FootprintWorldOptions &opt)
    {
        constexpr int C = 10, R = 5;
        LatticeSweepReport rep;
        avin::grid::OccupancyGrid empty(2 * C + 1, 2 * C + 1, opt.resolution);
        const auto base = FootprintWorld::create(empty, fp, opt);
        const auto &geom = *base->geometry;
        const int nh = geom.numHeadings();
        std::vector<std::set<std::pair<int, int>>> dense;
        for (int h = 0; h < nh; ++h)
            for (int m = 0; m < avin::search::NUM_ACTIONS_SE2; ++m)
                dense.push_back(denseSweptCells(geom, h, m, 3000));
        for (int dy = -R; dy <= R; ++dy)
            for (int dx = -R; dx <= R; ++dx)
            {
                auto g = empty;
                g.set(C + dx, C + dy, true);
                FootprintProblem p(FootprintWorld::create(g, fp, opt));
                const auto &env = *p.world()->lattice;
                const auto &mv = *p.motionValidator();
                for (int h = 0; h < nh; ++h)
                {
                    double x, y, yaw;
                    p.frame().poseOf({C, C, h}, x, y, yaw);
                    for (int m = 0; m < avin::search::NUM_ACTIONS_SE2; ++m)
                    {
                        const auto &mo = geom.motions()[m];
                        const bool hit = dense[h * avin::search::NUM_ACTIONS_SE2 + m].count({dx, dy}) != 0;
                        const bool lat = env.motionValid(C, C, h, m);
                        const auto a = p.latticeState(C, C, h), b = p.latticeState(C + mo.dx, C + mo.dy, h + mo.dHeading);
                        const bool val = p.spaceInformation()->checkMotion(a.get(), b.get());
                        if (hit && lat)
                        {
                            if (rep.latticeMisses == 0)
                                rep.missH = h, rep.missM = m, rep.missDx = dx, rep.missDy = dy;
                            ++rep.latticeMisses;
                        }
                        rep.validatorExtra += !hit && !val;
                        rep.validatorMisses += hit && val;
                    }
                }
            }
        rep.motions = static_cast<std::size_t>(nh) * avin::search::NUM_ACTIONS_SE2;
        return rep;
    }
}  // namespace

TEST(OmplSweptValidator, CornerClipMissedByPoseSamplingIsRejected)
{
    // Empty 6.4 m map with one occupied cell [3.8, 4.0] x [4.0, 4.2]. The base moves diagonally by
    // (0.2, 0.2) m at yaw 0 (6 steps of 0.047 m), so the (+0.4, +0.4) wheel's box [w - 0.015, w + 0.015]
    // (w = (3.935, 3.915) + u (1, 1)) overlaps the cell for u in (0.07, 0.08) only: left of x = 4.0 and
    // above y = 4.0 by up to 5 mm. The sampled poses have u = 0.0667 and 0.1: both miss it.
    const auto fp = avin::grid::Footprint::centauro();
    avin::grid::OccupancyGrid g(32, 32, 0.2);
    g.set(19, 20, true);
    FootprintProblem p(g, fp);
    const auto &si = p.spaceInformation();
    const auto s1 = p.state(3.535, 3.515, 0.0), s2 = p.state(3.735, 3.715, 0.0);
    ASSERT_TRUE(si->isValid(s1.get()));
    ASSERT_TRUE(si->isValid(s2.get()));
    EXPECT_EQ(p.motionValidator()->stepCount(s1.get(), s2.get()), 6u);
    EXPECT_TRUE(sampledValid(p, s1.get(), s2.get())) << "the old 1/4-cell pose sampling should miss this clip";
    EXPECT_FALSE(denseValid(p, s1.get(), s2.get())) << "the motion does clip the cell";
    EXPECT_FALSE(si->checkMotion(s1.get(), s2.get()));
    EXPECT_FALSE(si->checkMotion(s2.get(), s1.get()));  // and backwards
    std::pair<ob::State *, double> last{si->allocState(), -1.0};
    EXPECT_FALSE(si->checkMotion(s1.get(), s2.get(), last));
    EXPECT_GE(last.second, 0.0);
    EXPECT_LE(last.second, 0.07 / 0.2);  // before the clip
    EXPECT_TRUE(si->isValid(last.first));
    si->freeState(last.first);

    // Shifted 12 mm to +x: the wheel passes 2 mm right of the cell's corner. Translation sweeps are
    // exact, so this one is accepted.
    const auto t1 = p.state(3.547, 3.515, 0.0), t2 = p.state(3.747, 3.715, 0.0);
    EXPECT_TRUE(denseValid(p, t1.get(), t2.get()));
    EXPECT_TRUE(si->checkMotion(t1.get(), t2.get()));

    // A turn in place by 0.6 rad (7 steps of 0.0857 rad) through yaw pi/4, where the outer corner
    // (0.415, -0.415) of the (+0.4, -0.4) wheel (radius R = 0.5869 m, the farthest box point) points
    // along +x. The occupied cell [4.0, 4.2] x [3.0, 3.2] has its left edge 0.2 mm inside that circle:
    // the corner enters it for |yaw - pi/4| < acos(1 - 0.0002 / R) = 0.026 rad only, between the
    // sampled yaws pi/4 -+ 0.043.
    const double r = std::hypot(0.415, 0.415);
    avin::grid::OccupancyGrid h(32, 32, 0.2);
    h.set(20, 15, true);
    FootprintProblem q(h, fp);
    const auto &sq = q.spaceInformation();
    const double bx = 4.0 - r + 0.0002;
    const auto u1 = q.state(bx, 3.1, M_PI / 4 - 0.3), u2 = q.state(bx, 3.1, M_PI / 4 + 0.3);
    ASSERT_TRUE(sq->isValid(u1.get()));
    ASSERT_TRUE(sq->isValid(u2.get()));
    EXPECT_EQ(q.motionValidator()->stepCount(u1.get(), u2.get()), 7u);
    EXPECT_TRUE(sampledValid(q, u1.get(), u2.get())) << "the old 1/4-cell pose sampling should miss this clip";
    EXPECT_FALSE(denseValid(q, u1.get(), u2.get())) << "the turn does clip the cell";
    EXPECT_FALSE(sq->checkMotion(u1.get(), u2.get()));
    EXPECT_FALSE(sq->checkMotion(u2.get(), u1.get()));
    // 2 mm further from the cell: free, and accepted (the rotation bound is ~0.5 mm here).
    const auto v1 = q.state(bx - 0.002, 3.1, M_PI / 4 - 0.3), v2 = q.state(bx - 0.002, 3.1, M_PI / 4 + 0.3);
    EXPECT_TRUE(denseValid(q, v1.get(), v2.get()));
    EXPECT_TRUE(sq->checkMotion(v1.get(), v2.get()));
}

TEST(OmplSweptValidator, NeverAcceptsWhatADenseReferenceRejects)
{
    // Random short motions (translations, turns in place, both at once) between valid poses on random
    // SE(2) maps. Reference: FCL at <= 1 mm of wheel-box travel. The validator must never accept a
    // motion the reference rejects; it may reject a few that the reference accepts (the rotation bound).
    const auto fp = avin::grid::Footprint::centauro();
    avin::grid::Rng rng(20240601);
    std::size_t motions = 0, refInvalid = 0, conservative = 0, sampledMisses = 0;
    std::size_t byKind[3] = {0, 0, 0}, conservativeByKind[3] = {0, 0, 0};
    double metres = 0.0, secNew = 0.0, secOld = 0.0;
    std::size_t stepsTotal = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed)
    {
        FootprintProblem p(randomSe2Map(seed), fp);
        const auto &si = p.spaceInformation();
        const LatticeFrame &f = p.frame();
        int made = 0;
        for (int tries = 0; made < 260 && tries < 200000; ++tries)
        {
            const double x = f.minX() + rng.uniform01() * (f.maxX() - f.minX());
            const double y = f.minY() + rng.uniform01() * (f.maxY() - f.minY());
            const double yaw = -M_PI + rng.uniform01() * 2 * M_PI;
            const int kind = static_cast<int>(rng.uniformInt(0, 3));
            const double len = kind == 1 ? 0.0 : rng.uniform01() * 0.6;
            const double dir = rng.uniform01() * 2 * M_PI;
            const double dyaw = kind == 0 ? 0.0 : (kind == 1 ? -M_PI : -1.5) + rng.uniform01() * (kind == 1 ? 2 * M_PI : 3.0);
            const auto a = p.state(x, y, yaw);
            const auto b = p.state(x + len * std::cos(dir), y + len * std::sin(dir), yaw + dyaw);
            if (!si->isValid(a.get()) || !si->isValid(b.get()))
                continue;
            ++made;
            const bool ref = denseValid(p, a.get(), b.get());
            const auto t0 = std::chrono::steady_clock::now();
            const bool val = si->checkMotion(a.get(), b.get());
            const auto t1 = std::chrono::steady_clock::now();
            const bool old = sampledValid(p, a.get(), b.get());
            const auto t2 = std::chrono::steady_clock::now();
            ASSERT_TRUE(ref || !val) << "accepted a colliding motion: seed " << seed << " from (" << x << ", " << y
                                     << ", " << yaw << ") by (" << len * std::cos(dir) << ", " << len * std::sin(dir)
                                     << ", " << dyaw << ")";
            ++motions;
            ++byKind[kind];
            refInvalid += !ref;
            conservative += ref && !val;
            conservativeByKind[kind] += ref && !val;
            sampledMisses += !ref && old;
            secNew += std::chrono::duration<double>(t1 - t0).count();
            secOld += std::chrono::duration<double>(t2 - t1).count();
            metres += baseTravel(a.get(), b.get()) + fp.wheelRadius() * yawTravel(a.get(), b.get());
            stepsTotal += p.motionValidator()->stepCount(a.get(), b.get());
        }
    }
    const std::size_t refValid = motions - refInvalid;
    std::printf("[ swept ] %zu motions (%zu translations, %zu turns, %zu both), %zu collide (dense 1 mm); "
                "validator: 0 missed, %zu conservative (%.2f%% of the free ones; by kind %zu / %zu / %zu); "
                "the old 1/4-cell pose sampling missed %zu\n",
                motions, byKind[0], byKind[1], byKind[2], refInvalid, conservative,
                100.0 * static_cast<double>(conservative) / static_cast<double>(refValid), conservativeByKind[0],
                conservativeByKind[1], conservativeByKind[2], sampledMisses);
    std::printf("[ swept ] %.1f m of wheel travel, %.1f steps per metre; validator %.2f us/m, old sampling %.2f us/m\n",
                metres, static_cast<double>(stepsTotal) / metres, 1e6 * secNew / metres, 1e6 * secOld / metres);
    EXPECT_GE(motions, 2500u);
    EXPECT_GT(refInvalid, motions / 10) << "too few colliding motions for a meaningful comparison";
    EXPECT_GT(refValid, motions / 10);
    EXPECT_EQ(conservativeByKind[0], 0u) << "translations are checked exactly";
    EXPECT_LT(conservative, refValid / 50 + 1) << "more than 2% of the free motions rejected";
    EXPECT_GT(sampledMisses, 0u) << "the distribution should contain clips that pose sampling misses";
}

TEST(OmplSweptValidator, LastValidStateLiesOnAFreePrefix)
{
    const auto fp = avin::grid::Footprint::centauro();
    avin::grid::Rng rng(77);
    std::size_t stopped = 0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
    {
        FootprintProblem p(randomSe2Map(seed), fp);
        const auto &si = p.spaceInformation();
        const LatticeFrame &f = p.frame();
        ob::State *last = si->allocState();
        for (int i = 0; i < 3000 && stopped < 300 * seed; ++i)
        {
            const auto a = p.state(f.minX() + rng.uniform01() * (f.maxX() - f.minX()),
                                   f.minY() + rng.uniform01() * (f.maxY() - f.minY()), -M_PI + rng.uniform01() * 2 * M_PI);
            const auto b = p.state(a->getX() + rng.uniform01() * 1.6 - 0.8, a->getY() + rng.uniform01() * 1.6 - 0.8,
                                   a->getYaw() + rng.uniform01() * 2.0 - 1.0);
            if (!si->isValid(a.get()))
                continue;
            std::pair<ob::State *, double> lv{last, -1.0};
            const bool ok = si->checkMotion(a.get(), b.get(), lv);
            ASSERT_EQ(ok, si->checkMotion(a.get(), b.get()));
            if (ok)
                continue;
            ++stopped;
            ASSERT_GE(lv.second, 0.0);
            ASSERT_LT(lv.second, 1.0);
            ASSERT_TRUE(si->isValid(last));
            ASSERT_TRUE(denseValid(p, a.get(), last)) << "the prefix up to lastValid must be free";
        }
        si->freeState(last);
    }
    EXPECT_GT(stopped, 300u);
}

TEST(OmplSweptValidator, ThreadSafe)
{
    const auto fp = avin::grid::Footprint::centauro();
    FootprintProblem p(randomSe2Map(5), fp);
    const auto &si = p.spaceInformation();
    avin::grid::Rng rng(5);
    std::vector<ob::ScopedState<ob::SE2StateSpace>> from, to;
    for (int i = 0; i < 2000; ++i)
    {
        const double x = -1.3 + rng.uniform01() * 6.4, y = 2.7 + rng.uniform01() * 6.4;
        const double yaw = -M_PI + rng.uniform01() * 2 * M_PI;
        from.push_back(p.state(x, y, yaw));
        to.push_back(p.state(x + rng.uniform01() - 0.5, y + rng.uniform01() - 0.5, yaw + rng.uniform01() * 2 - 1));
    }
    std::vector<char> ref(from.size());
    for (std::size_t i = 0; i < from.size(); ++i)
        ref[i] = si->checkMotion(from[i].get(), to[i].get());
    std::vector<std::vector<char>> out(4, std::vector<char>(from.size()));
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back(
            [&, t]
            {
                for (std::size_t i = 0; i < from.size(); ++i)
                    out[t][i] = si->checkMotion(from[i].get(), to[i].get());
            });
    for (auto &th : threads)
        th.join();
    for (int t = 0; t < 4; ++t)
        EXPECT_EQ(out[t], ref) << "thread " << t;
    std::size_t accepted = 0;
    for (char r : ref)
        accepted += r != 0;
    EXPECT_GT(accepted, ref.size() / 20);
    EXPECT_LT(accepted, ref.size() * 19 / 20);
}

TEST(OmplSweptValidator, MapBorderIsAnObstacle)
{
    const auto fp = avin::grid::Footprint::centauro();
    FootprintProblem p(avin::grid::OccupancyGrid(32, 32, 0.2), fp);
    const auto &si = p.spaceInformation();
    // Wheel box outer edge at x = 0.4 + 0.015 from the base: a base at x = 0.415 touches the border.
    EXPECT_TRUE(si->checkMotion(p.state(0.415, 2.0, 0.0).get(), p.state(0.415, 3.0, 0.0).get()));
    EXPECT_TRUE(si->checkMotion(p.state(0.6, 2.0, 0.0).get(), p.state(0.6, 3.0, 0.0).get()));
    // A turn in place near the border: the wheel corners swing out to radius 0.587 m > 0.5 m.
    EXPECT_FALSE(si->checkMotion(p.state(0.5, 3.0, 0.0).get(), p.state(0.5, 3.0, 1.0).get()));
    EXPECT_TRUE(si->checkMotion(p.state(0.6, 3.0, 0.0).get(), p.state(0.6, 3.0, 1.0).get()));
    // The raw sweep check (no validity checker): leaving the map is refused.
    const auto &mv = *p.motionValidator();
    EXPECT_FALSE(mv.sweepFree(0.5, 3.0, 0.0, -0.2, 0.0, 0.0, 4));
    EXPECT_TRUE(mv.sweepFree(0.5, 3.0, 0.0, 0.2, 0.0, 0.0, 4));
    EXPECT_FALSE(mv.sweepFree(std::nan(""), 3.0, 0.0, 0.2, 0.0, 0.0, 4));
}

TEST(OmplSweptValidator, LatticeSweepsAtTheDefaultSettingsCoverTheContinuousSweep)
{
    // Centauro, 0.2 m cells, 16 headings, 1/4-cell sweep step (the defaults): for every lattice motion
    // and every single occupied cell near it, the lattice rejects the motion whenever a dense sampling
    // of the continuous sweep (3000 poses per motion) touches the cell, and so does the validator.
    const auto rep = compareLatticeSweeps(avin::grid::Footprint::centauro(), FootprintWorldOptions{0.2, 16, 0.25});
    std::printf("[ lattice 16 ] %zu motions: %zu lattice misses, validator: %zu misses, %zu conservative cells\n",
                rep.motions, rep.latticeMisses, rep.validatorMisses, rep.validatorExtra);
    EXPECT_EQ(rep.latticeMisses, 0u) << "heading " << rep.missH << " motion " << rep.missM << " cell offset "
                                     << rep.missDx << "," << rep.missDy;
    EXPECT_EQ(rep.validatorMisses, 0u);
}

TEST(OmplSweptValidator, LatticeSweepsAt32HeadingsMissCornerClips)
{
    // The search layer samples lattice motions at <= 1/4 cell of wheel travel, like the old validator.
    // With 32 headings (or another footprint) the 3 cm wheels can jump over a cell corner between two
    // samples: this documents such a miss (a defect of the search layer, reported, not fixed here).
    // When SE2LatticeGeometry's swept cells become exact, this test fails: invert its expectation.
    const auto rep = compareLatticeSweeps(avin::grid::Footprint::centauro(), FootprintWorldOptions{0.2, 32, 0.25});
    std::printf("[ lattice 32 ] %zu motions: %zu lattice misses (first: heading %d motion %d cell offset %d,%d), "
                "validator: %zu misses, %zu conservative cells\n",
                rep.motions, rep.latticeMisses, rep.missH, rep.missM, rep.missDx, rep.missDy, rep.validatorMisses,
                rep.validatorExtra);
    EXPECT_GT(rep.latticeMisses, 0u);
    EXPECT_EQ(rep.validatorMisses, 0u);
}
