#pragma once
// The one A* implementation of the library, templated on the environment.
//
// An Environment provides
//   int numStates() const;
//   template <class F> void forEachSuccessor(int state, F &&f) const;   // calls f(int next, double cost)
// States are dense ids 0..numStates()-1, so all search data lives in flat arrays indexed by id; the
// arrays are stamped per query, so a query touches only the states it reaches (no O(N) clearing).
// Tie-breaking is deterministic: lower f first, then higher g (deeper), then lower state id. That is a
// strict total order on OPEN's entries, so the expansions (and the paths, costs and parents) are the
// same whatever the heap layout: only the speed depends on it.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

namespace avin::search
{
    constexpr double INFINITE_COST = std::numeric_limits<double>::infinity();

    struct SearchStats
    {
        std::size_t expansions{0};  ///< states taken from OPEN and expanded
        std::size_t generated{0};   ///< successor states whose cost improved (pushed on OPEN)
    };

    struct SearchResult
    {
        bool found{false};
        bool stopped{false};    ///< the stop callback (termination condition) ended the search
        bool exhausted{false};  ///< SearchOptions::maxExpansions ended the search (not: "no path")
        double cost{INFINITE_COST};
        std::vector<int> path;  ///< start ... goal, empty when not found
        SearchStats stats;
    };

    struct SearchOptions
    {
        double weight{1.0};  ///< f = g + weight * h (weighted A*; 1 = A*)
        /** Polled every checkInterval expansions; returning true ends the search (result.stopped). */
        std::function<bool()> stop;
        std::size_t checkInterval{256};
        std::size_t maxExpansions{std::numeric_limits<std::size_t>::max()};
    };

    /** A heuristic that is zero everywhere (Dijkstra). */
    struct ZeroHeuristic
    {
        double operator()(int) const
        {
            return 0.0;
        }
    };

    template <class Env>
    class AStar
    {
    public:
        /** Search memory per state, allocated at construction: one 16-byte record (g, parent, stamp).
         *  OPEN adds 24 bytes per entry (at most one per improvement of a state's g). */
        static constexpr std::size_t BYTES_PER_STATE = 16;

        explicit AStar(const Env &&) = delete;  // would dangle
        /** The environment must outlive the search (it is held by reference). */
        explicit AStar(const Env &env) : env_(env), states_(static_cast<std::size_t>(env.numStates()))
        {
        }

        /** Shortest path from @p start to the first state for which isGoal(state) holds. */
        template <class GoalTest, class Heuristic>
        SearchResult solve(int start, GoalTest &&isGoal, Heuristic &&h, const SearchOptions &opt = {})
        {
            SearchResult res;
            newQuery();
            open_.clear();
            hasHeld_ = false;
            const std::uint32_t open = query_, closed = query_ + 1;
            {
                StateRecord &r = states_[static_cast<std::size_t>(start)];
                r.g = 0.0;
                r.parent = -1;
                r.stamp = open;
            }
            push(start, ordered(roundKey(opt.weight * h(start))), 0.0);
            std::size_t sinceCheck = 0;
            const double weight = opt.weight;
            while (hasHeld_ || !open_.empty())
            {
                const int topId = static_cast<int>(pop());
                StateRecord &rec = states_[static_cast<std::size_t>(topId)];
                if (rec.stamp == closed)
                    continue;  // stale entry (lazy deletion)
                rec.stamp = closed;
                if (isGoal(topId))
                {
                    res.found = true;
                    res.cost = rec.g;
                    res.path = extractPath(topId);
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
                const int parent = topId;
                std::size_t generated = 0;
                env_.forEachSuccessor(topId, [&](int next, double cost) {
                    StateRecord &n = states_[static_cast<std::size_t>(next)];
                    const double gNew = gTop + cost;
                    // Touched in this query (open or closed) and not improved: nothing to do.
                    if ((n.stamp | 1u) == closed && gNew >= n.g)
                        return;
                    const double hNext = h(next);
                    if (hNext == INFINITE_COST)
                        return;  // an admissible heuristic says the goal is unreachable from here
                    // Only an inconsistent heuristic (or weight > 1) can improve a closed state;
                    // re-open it (stamp = open) so the result stays exact for admissible heuristics.
                    // (The older entries of an improved state stay on OPEN and pop as stale: lazy
                    // deletion, as the order of expansions under re-opening depends on them.)
                    n.g = gNew;
                    n.parent = parent;
                    n.stamp = open;
                    push(next, ordered(roundKey(gNew + weight * hNext)), gNew);
                    ++generated;
                });
                res.stats.generated += generated;
            }
            lastStats_ = res.stats;
            return res;
        }

        /** Convenience: single goal state. */
        template <class Heuristic>
        SearchResult solve(int start, int goal, Heuristic &&h, const SearchOptions &opt = {})
        {
            return solve(start, [goal](int s) { return s == goal; }, std::forward<Heuristic>(h), opt);
        }

        /** Dijkstra from @p source over all reachable states. Afterwards cost(s) and pathTo(s) answer
         *  for every state (INFINITE_COST / empty path if unreachable). */
        SearchStats dijkstra(int source)
        {
            const auto r = solve(source, [](int) { return false; }, ZeroHeuristic{});
            return r.stats;
        }
        /** Dijkstra with @p opt (its stop callback, checked every opt.checkInterval expansions). */
        SearchResult dijkstra(int source, const SearchOptions &opt)
        {
            return solve(source, [](int) { return false; }, ZeroHeuristic{}, opt);
        }

        /** Cost of @p s in the last query (INFINITE_COST if not reached). */
        double cost(int s) const
        {
            const StateRecord &r = states_[static_cast<std::size_t>(s)];
            return touched(r) ? r.g : INFINITE_COST;
        }
        /** True when @p s was closed (its cost is final) in the last query. */
        bool isClosed(int s) const
        {
            return query_ != 0 && states_[static_cast<std::size_t>(s)].stamp == query_ + 1;
        }
        /** Path from the last query's source to @p s (empty if not reached). */
        std::vector<int> pathTo(int s) const
        {
            return touched(states_[static_cast<std::size_t>(s)]) ? extractPath(s) : std::vector<int>{};
        }
        /** Full cost field of the last query (INFINITE_COST where unreached). */
        std::vector<double> costField() const
        {
            std::vector<double> out;
            costField(out);
            return out;
        }
        /** The same, written into @p out (resized to numStates()): no allocation when it has the size. */
        void costField(std::vector<double> &out) const
        {
            out.resize(states_.size());
            for (std::size_t i = 0; i < states_.size(); ++i)
                out[i] = touched(states_[i]) ? states_[i].g : INFINITE_COST;
        }
        const SearchStats &lastStats() const
        {
            return lastStats_;
        }
        const Env &environment() const
        {
            return env_;
        }

    private:
        // Per state: everything a successor test touches, in one 16-byte record (one cache line).
        // stamp == query_: reached (on OPEN) in the current query; query_ + 1: closed; anything else:
        // not reached. query_ is even and grows by 2 per query, so no O(N) clearing between queries.
        struct StateRecord
        {
            double g{0.0};
            std::int32_t parent{-1};
            std::uint32_t stamp{0};
        };
        static_assert(sizeof(StateRecord) == BYTES_PER_STATE, "StateRecord layout");

        // An OPEN entry. The order "lower f, then higher g, then lower id" is kept as unsigned integer
        // keys, fKey = ordered(f) and gKey = ~ordered(g), where ordered() maps doubles to uint64
        // monotonically (for every non-NaN value, with -0 < +0; neither zero sign ever reaches it: f
        // comes from roundKey, g from 0 + costs). Then (fKey, gKey, id) compares lexicographically as one
        // 160-bit number: on x86-64 one compare and two subtractions with borrow.
        struct Node
        {
            std::uint64_t fKey;
            std::uint64_t gKey;
            std::uint32_t id;
        };
        static std::uint64_t ordered(double d)
        {
            std::uint64_t u;
            std::memcpy(&u, &d, sizeof u);
            const std::uint64_t sign = static_cast<std::uint64_t>(static_cast<std::int64_t>(u) >> 63);
            return u ^ (sign | (std::uint64_t{1} << 63));  // negative: all bits flipped; else the sign bit
        }
        /** Whether a leaves OPEN before b: lower f, then higher g (deeper), then lower id. A strict total
         *  order on the entries (an id is pushed again only with a lower g), so the order of expansions
         *  does not depend on how the heap is organised. Branch-free: the heap's child selection is
         *  data-dependent and would mispredict. */
        static bool before(std::uint64_t fa, std::uint64_t ga, std::uint32_t ia, const Node &b)
        {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(AVIN_SEARCH_PORTABLE)
            // The borrow chain of (fa, ga, ia) - (b.fKey, b.gKey, b.id): cmp + sbb + sbb.
            unsigned long long diff;
            unsigned char borrow = ia < b.id;
#if defined(__clang__)
            borrow = __builtin_ia32_subborrow_u64(borrow, ga, b.gKey, &diff);
            borrow = __builtin_ia32_subborrow_u64(borrow, fa, b.fKey, &diff);
#else
            borrow = __builtin_ia32_sbb_u64(borrow, ga, b.gKey, &diff);
            borrow = __builtin_ia32_sbb_u64(borrow, fa, b.fKey, &diff);
#endif
            return borrow != 0;
#else
            return (fa < b.fKey) | ((fa == b.fKey) & ((ga < b.gKey) | ((ga == b.gKey) & (ia < b.id))));
#endif
        }
        static bool before(const Node &a, const Node &b)
        {
            return before(a.fKey, a.gKey, a.id, b);
        }
        /** std::round(f * 1e9) * 1e-9 (round half away from zero), without the libm call or a branch.
         *  Exact: for |x| < 2^52, x - trunc(x) is exact (Sterbenz) and so is trunc(x) +- 1; the
         *  result is never -0. */
        static double roundKey(double f)
        {
            const double x = f * 1e9;
            if (x > -4.0e15 && x < 4.0e15)
            {
                const double t = static_cast<double>(static_cast<std::int64_t>(x));
                const double frac = x - t;
                const double r = t + static_cast<double>(frac >= 0.5) - static_cast<double>(frac <= -0.5);
                return r * 1e-9;
            }
            return std::round(x) * 1e-9;
        }

        bool touched(const StateRecord &r) const
        {
            return query_ != 0 && (r.stamp | 1u) == query_ + 1;
        }
        void newQuery()
        {
            query_ += 2;
            if (query_ == 0)
            {
                // Stamp wrapped around after 2^31 queries: clear once.
                for (auto &r : states_)
                    r.stamp = 0;
                query_ = 2;
            }
        }
        // OPEN: a 4-ary min-heap (shallower than a binary heap; the four children share a cache line or two).
        static constexpr std::size_t ARITY = 4;
        // The entries are moved as three scalars wherever one was just written: a 16-byte copy of a
        // struct written by 8-byte stores a few cycles earlier stalls on store-to-load forwarding.
        static void setNode(Node &dst, std::uint64_t fKey, std::uint64_t gKey, std::uint32_t id)
        {
            dst.fKey = fKey;
            dst.gKey = gKey;
            dst.id = id;
        }
        /** @p fKey: ordered(roundKey(f)). f is rounded to 1e-9 for ordering only (g stays exact): equal-f
         *  states then really tie, and the deeper one wins instead of whichever rounding noise favoured
         *  (2.3x fewer expansions on open 2D maps). */
        void push(int id, std::uint64_t fKey, double g)
        {
            const std::uint64_t gKey = ~ordered(g);
            const auto uid = static_cast<std::uint32_t>(id);
            // OPEN = the heap plus one held-out entry, the best one pushed since the last pop. In open
            // space the next state to expand is usually a successor of the last one (same f, deeper):
            // it then never enters the heap. Still one priority queue under one strict order, so the
            // expansions are the same.
            if (!hasHeld_)
            {
                setNode(held_, fKey, gKey, uid);
                hasHeld_ = true;
            }
            else if (before(fKey, gKey, uid, held_))
            {
                heapPush(held_.fKey, held_.gKey, held_.id);
                setNode(held_, fKey, gKey, uid);
            }
            else
                heapPush(fKey, gKey, uid);
        }
        /** Removes the first entry of OPEN (not empty) and returns its state. */
        std::uint32_t pop()
        {
            if (hasHeld_ && (open_.empty() || before(held_, open_.front())))
            {
                hasHeld_ = false;
                return held_.id;
            }
            return heapPop();
        }
        void heapPush(std::uint64_t fKey, std::uint64_t gKey, std::uint32_t id)
        {
            std::size_t i = open_.size();
            open_.emplace_back();
            Node *heap = open_.data();
            while (i > 0)
            {
                const std::size_t p = (i - 1) / ARITY;
                if (!before(fKey, gKey, id, heap[p]))
                    break;
                heap[i] = heap[p];
                i = p;
            }
            setNode(heap[i], fKey, gKey, id);
        }
        std::uint32_t heapPop()
        {
            // Bottom-up deletion: move the hole at the root down along the best children to a leaf
            // (no comparison against the moved element on the way), then sift the last element up
            // from there; it came from the bottom, so that usually stops at once.
            Node *heap = open_.data();
            const std::uint32_t top = heap[0].id;
            const std::size_t n = open_.size() - 1;
            const std::uint64_t lastF = heap[n].fKey, lastG = heap[n].gKey;
            const std::uint32_t lastId = heap[n].id;
            open_.pop_back();
            if (n == 0)
                return top;
            std::size_t i = 0;
            for (;;)
            {
                const std::size_t c = ARITY * i + 1;
                if (c >= n)
                    break;
                std::size_t best;
                if (ARITY == 4 && c + 4 <= n)
                {
                    // All four children: a branch-free tournament.
                    // (index arithmetic instead of ?: so that the compiler emits no branches)
                    const std::size_t b01 = c + static_cast<std::size_t>(before(heap[c + 1], heap[c]));
                    const std::size_t b23 = c + 2 + static_cast<std::size_t>(before(heap[c + 3], heap[c + 2]));
                    const std::size_t take23 = static_cast<std::size_t>(0) - static_cast<std::size_t>(before(heap[b23], heap[b01]));
                    best = b01 ^ ((b01 ^ b23) & take23);
                }
                else
                {
                    best = c;
                    const std::size_t end = c + ARITY < n ? c + ARITY : n;
                    for (std::size_t k = c + 1; k < end; ++k)
                    {
                        const std::size_t take = static_cast<std::size_t>(0) - static_cast<std::size_t>(before(heap[k], heap[best]));
                        best ^= (best ^ k) & take;
                    }
                }
                heap[i] = heap[best];
                i = best;
            }
            while (i > 0)
            {
                const std::size_t p = (i - 1) / ARITY;
                if (!before(lastF, lastG, lastId, heap[p]))
                    break;
                heap[i] = heap[p];
                i = p;
            }
            setNode(heap[i], lastF, lastG, lastId);
            return top;
        }
        std::vector<int> extractPath(int s) const
        {
            // Two walks up the parent chain: the length, then the states from the back (one allocation).
            std::size_t length = 0;
            for (int cur = s; cur != -1; cur = states_[static_cast<std::size_t>(cur)].parent)
                ++length;
            std::vector<int> path(length);
            for (int cur = s; cur != -1; cur = states_[static_cast<std::size_t>(cur)].parent)
                path[--length] = cur;
            return path;
        }

        const Env &env_;
        std::vector<StateRecord> states_;
        std::uint32_t query_{0};
        std::vector<Node> open_;  // 4-ary heap
        Node held_{};
        bool hasHeld_{false};
        SearchStats lastStats_;
    };
}  // namespace avin::search
