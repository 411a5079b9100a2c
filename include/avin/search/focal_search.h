#pragma once
// Focal search (Pearl & Kim 1982, "A*_epsilon"): bounded-suboptimal best-first search with two
// heuristics. OPEN is ordered by f = g + h with an admissible h; FOCAL holds the OPEN entries with
// f <= bound * f_min and is ordered by a second, free "focal" heuristic (e.g. a learned cost-to-go
// that need not be admissible). Expanding from FOCAL keeps the returned cost <= bound * optimal, and
// the search is complete on finite graphs: it finds a solution whenever one exists.
//
// Why it is correct (with an admissible h): while the goal is not expanded, some OPEN state n on an
// optimal path has g(n) optimal (closed states are re-opened when their g improves), so f_min <=
// f(n) <= C*. The goal is expanded from FOCAL, so its cost g = f <= bound * f_min <= bound * C*.
//
// Implementation: three binary heaps with lazy deletion, all keyed by (value, id) so that the order
// of expansions is deterministic: OPEN (by f, only to know f_min), PENDING (OPEN entries not yet in
// FOCAL, by f) and FOCAL (by focal value, then f, then id). An entry is stale when its state has been
// expanded with that g or has since got a lower g.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

#include "avin/search/astar.h"

namespace avin::search
{
    struct FocalOptions
    {
        /// Suboptimality bound w >= 1: the solution costs at most w x the optimal cost.
        double bound{1.0};
        /// Called every checkInterval expansions; returning true stops the search.
        std::function<bool()> stop;
        std::size_t checkInterval{256};
        std::size_t maxExpansions{static_cast<std::size_t>(-1)};
    };

    /** The absolute margin of FocalSearch's f <= bound x f_min tests (float noise in path costs). */
    constexpr double FOCAL_TOLERANCE = 1e-9;

    template <class Env>
    class FocalSearch
    {
    public:
        explicit FocalSearch(const Env &&) = delete;  // would dangle
        /** The environment must outlive the search. */
        explicit FocalSearch(const Env &env) : env_(env), states_(static_cast<std::size_t>(env.numStates()))
        {
        }

        /** @p h: admissible heuristic (INFINITE_COST prunes); @p focal: any finite estimate, lower =
         *  expanded first among the states within the bound. */
        template <class GoalTest, class Heuristic, class FocalHeuristic>
        SearchResult solve(int start, GoalTest &&isGoal, Heuristic &&h, FocalHeuristic &&focal,
                           const FocalOptions &opt = {})
        {
            SearchResult res;
            ++query_;
            open_ = {};
            pending_ = {};
            focal_ = {};
            const double w = opt.bound;
            auto reach = [&](int s, double g, int parent) {
                Record &r = states_[static_cast<std::size_t>(s)];
                const double hs = h(s);
                if (hs == INFINITE_COST)
                    return false;
                r.g = g;
                r.h = hs;
                r.parent = parent;
                r.query = query_;
                r.closed = false;
                const double f = g + hs;
                open_.push({f, g, s});
                if (f <= w * fMin_ + EPS)
                    focal_.push({focal(s), f, g, s});
                else
                    pending_.push({f, g, s});
                return true;
            };
            fMin_ = h(start);
            if (!reach(start, 0.0, -1))
                return res;
            std::size_t sinceCheck = 0;
            while (true)
            {
                // f_min over the live OPEN entries; when it rose, move the newly admitted entries
                // from PENDING into FOCAL.
                while (!open_.empty() && stale(open_.top()))
                    open_.pop();
                if (open_.empty())
                    break;
                // (With a consistent h f_min never falls; with an inconsistent admissible one it can,
                // and FOCAL entries admitted under a higher f_min go back to PENDING below.)
                fMin_ = open_.top().f;
                while (!pending_.empty() && pending_.top().f <= w * fMin_ + EPS)
                {
                    const Entry e = pending_.top();
                    pending_.pop();
                    if (!stale(e))
                        focal_.push({focal(e.id), e.f, e.g, e.id});
                }
                while (!focal_.empty() && (stale(focal_.top()) || focal_.top().f > w * fMin_ + EPS))
                {
                    const FocalEntry e = focal_.top();
                    focal_.pop();
                    if (!stale(e))
                        pending_.push({e.f, e.g, e.id});
                }
                // Not empty: the live top of OPEN has f = f_min <= w f_min and is in FOCAL.
                if (focal_.empty())
                    break;
                const FocalEntry top = focal_.top();
                focal_.pop();
                Record &rec = states_[static_cast<std::size_t>(top.id)];
                rec.closed = true;
                if (isGoal(top.id))
                {
                    res.found = true;
                    res.cost = rec.g;
                    res.path = extractPath(top.id);
                    break;
                }
                if (res.stats.expansions >= opt.maxExpansions)
                {
                    res.exhausted = true;
                    break;
                }
                ++res.stats.expansions;
                if (opt.stop && ++sinceCheck >= opt.checkInterval)
                {
                    sinceCheck = 0;
                    if (opt.stop())
                    {
                        res.stopped = true;
                        break;
                    }
                }
                const double gTop = rec.g;
                env_.forEachSuccessor(top.id, [&](int next, double cost) {
                    const Record &n = states_[static_cast<std::size_t>(next)];
                    const double gNew = gTop + cost;
                    if (n.query == query_ && gNew >= n.g)
                        return;  // not improved (re-opening closed states when it is: the bound needs it)
                    if (reach(next, gNew, top.id))
                        ++res.stats.generated;
                });
            }
            return res;
        }

        /** Cost of @p s in the last query (INFINITE_COST if not reached). */
        double cost(int s) const
        {
            const Record &r = states_[static_cast<std::size_t>(s)];
            return r.query == query_ ? r.g : INFINITE_COST;
        }

        /** Path from the last query's start to @p s (empty if not reached). */
        std::vector<int> pathTo(int s) const
        {
            return states_[static_cast<std::size_t>(s)].query == query_ ? extractPath(s) : std::vector<int>{};
        }
        const Env &environment() const
        {
            return env_;
        }

    private:
        static constexpr double EPS = FOCAL_TOLERANCE;
        struct Record
        {
            double g{0.0};
            double h{0.0};
            int parent{-1};
            bool closed{false};
            std::uint32_t query{0};
        };
        struct Entry
        {
            double f, g;
            int id;
            bool operator>(const Entry &o) const
            {
                // min-heap on f, then deeper (higher g) first, then lower id
                if (f != o.f)
                    return f > o.f;
                if (g != o.g)
                    return g < o.g;
                return id > o.id;
            }
        };
        struct FocalEntry
        {
            double focal, f, g;
            int id;
            bool operator>(const FocalEntry &o) const
            {
                if (focal != o.focal)
                    return focal > o.focal;
                if (f != o.f)
                    return f > o.f;
                if (g != o.g)
                    return g < o.g;
                return id > o.id;
            }
        };
        template <class E>
        bool stale(const E &e) const
        {
            const Record &r = states_[static_cast<std::size_t>(e.id)];
            return r.closed || r.g != e.g;
        }
        std::vector<int> extractPath(int s) const
        {
            std::vector<int> path;
            for (int v = s; v != -1; v = states_[static_cast<std::size_t>(v)].parent)
                path.push_back(v);
            std::reverse(path.begin(), path.end());
            return path;
        }

        const Env &env_;
        std::vector<Record> states_;
        std::uint32_t query_{0};
        double fMin_{0.0};
        std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open_, pending_;
        std::priority_queue<FocalEntry, std::vector<FocalEntry>, std::greater<FocalEntry>> focal_;
    };
}  // namespace avin::search
