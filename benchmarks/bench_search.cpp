// Google Benchmark program for the search layer: our A* on the 2D grid and the SE(2) lattice, and the
// same queries through boost::astar_search, in four variants (same queries, same heuristic functor,
// same validity via our forEachSuccessor, paths extracted on both sides):
//   boost/                  a CSR graph built once per map at setup; the query time is the search only
//                           (boost at its best: graph construction not counted at all)
//   boost_amortised/        the same searches, plus the map's CSR build time divided by the number of
//                           queries on that map (4 per map at 32, 16 at 128 and 2D/1024, 32 at SE2/256)
//   boost_build_per_query/  the CSR graph built inside every query, as when the map changes per query
//                           (only on maps of <= 20000 states: seconds per query on the large ones)
//   boost_implicit/         no graph at all: an IncidenceGraph whose out_edges are generated on demand,
//                           astar_search_no_init with hash-map property maps (what a user writes for a
//                           lattice too large to build)
//
// Protocol (the paper's): start at the map centre, a random reachable goal (SE(2): random reachable
// pose, so a random goal heading), a fixed set of solvable queries per scenario drawn with a fixed
// seed, cycled in order. Every benchmark runs whole passes over its query set (so each query weighs
// the same), enough passes to fill --benchmark_min_time (at least one). Per benchmark it reports the
// median and mean time per query, expansions per query and expansions per second; at the end a summary
// prints boost/ours ratios and the project's targets.
//
//   bench_search [--benchmark_min_time=0.2] [--benchmark_filter=SE2/32] [--avin_queries=N]
//
// --benchmark_filter also decides what is set up: scenarios without a matching benchmark are not built,
// and boost graphs only for boost benchmarks (so a profiler run of one benchmark stays short).
// --avin_queries=N: N queries per scenario instead of 64, spread over min(N, maps) maps (another query set).
//
// Statistics: "median_us" is the median over all timed queries; "best_median_us" is the median over
// the queries of each query's fastest pass, and "best_exp/s" the expansions per second over those
// fastest passes: robust estimates on a shared (noisy) machine, where preemption only adds time.
#include <benchmark/benchmark.h>

#include <boost/graph/astar_search.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <unordered_map>
#include <regex>
#include <string>
#include <utility>
#include <tuple>
#include <vector>

#include "avin/grid/footprint.h"
#include "avin/grid/generators.h"
#include "avin/grid/occupancy_grid.h"
#include "avin/grid/random.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace
{
    using Clock = std::chrono::steady_clock;
    using avin::grid::OccupancyGrid;
    using avin::grid::Rng;
    namespace search = avin::search;

    constexpr std::uint64_t QUERY_SEED = 20190622;  // fixed: the same queries on every run
    constexpr double COST_TOL = 1e-9;

    [[noreturn]] void fail(const std::string &what)
    {
        std::fprintf(stderr, "bench_search: %s\n", what.c_str());
        std::exit(2);
    }

    double seconds(Clock::time_point a, Clock::time_point b)
    {
        return std::chrono::duration<double>(b - a).count();
    }

    // ------------------------------------------------------------------------------------------------
    // Boost.Graph side: the explicit graph a boost user would build once, and astar_search on it.
    // ------------------------------------------------------------------------------------------------

    struct EdgeWeight
    {
        double w;
    };
    // CSR with 32-bit vertex and edge indices: the most compact and fastest BGL representation, so the
    // ratio is against boost at its best.
    using CsrGraph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, EdgeWeight,
                                                        boost::no_property, std::uint32_t, std::uint32_t>;
    using CsrVertex = boost::graph_traits<CsrGraph>::vertex_descriptor;

    struct FoundGoal
    {
    };

    class GoalVisitor : public boost::default_astar_visitor
    {
    public:
        GoalVisitor(CsrVertex goal, std::size_t *examined) : goal_(goal), examined_(examined)
        {
        }
        template <class Graph>
        void examine_vertex(CsrVertex u, const Graph &)
        {
            ++*examined_;
            if (u == goal_)
                throw FoundGoal{};  // the BGL idiom for stopping at the goal
        }

    private:
        CsrVertex goal_;
        std::size_t *examined_;
    };

    template <class H>
    class BoostHeuristic : public boost::astar_heuristic<CsrGraph, double>
    {
    public:
        explicit BoostHeuristic(const H *h) : h_(h)
        {
        }
        double operator()(CsrVertex v) const
        {
            return (*h_)(static_cast<int>(v));
        }

    private:
        const H *h_;
    };

    class BoostAStar
    {
    public:
        /** Builds the explicit graph from env.forEachSuccessor over the states for which valid(s). */
        template <class Env, class Valid>
        BoostAStar(const Env &env, Valid &&valid, bool report = true)
        {
            const auto t0 = Clock::now();
            const int n = env.numStates();
            std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
            std::vector<EdgeWeight> weights;
            for (int s = 0; s < n; ++s)
            {
                if (!valid(s))
                    continue;
                env.forEachSuccessor(s, [&](int t, double c) {
                    edges.emplace_back(static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(t));
                    weights.push_back({c});
                });
            }
            graph_ = CsrGraph(boost::edges_are_sorted, edges.begin(), edges.end(), weights.begin(),
                              static_cast<std::uint32_t>(n));
            pred_.resize(n);
            dist_.resize(n);
            rank_.resize(n);
            color_.resize(n);
            buildSeconds_ = seconds(t0, Clock::now());
            if (report && n >= 100000)  // the large maps only: what a boost user pays once per map
                std::fprintf(stderr, "bench_search: boost CSR graph, %d vertices, %zu edges, built in %.3f s\n", n,
                             edges.size(), buildSeconds_);
        }
        /** Wall time of the constructor: edge list from forEachSuccessor, CSR, property vectors. */
        double buildSeconds() const
        {
            return buildSeconds_;
        }

        /** Returns (cost, examined vertices); cost is infinite when the goal is not reached. */
        template <class H>
        std::pair<double, std::size_t> solve(int start, int goal, const H &h)
        {
            std::size_t examined = 0;
            const auto index = boost::get(boost::vertex_index, graph_);
            try
            {
                boost::astar_search(graph_, static_cast<CsrVertex>(start), BoostHeuristic<H>(&h),
                                    boost::visitor(GoalVisitor(static_cast<CsrVertex>(goal), &examined))
                                        .weight_map(boost::get(&EdgeWeight::w, graph_))
                                        .predecessor_map(boost::make_iterator_property_map(pred_.begin(), index))
                                        .distance_map(boost::make_iterator_property_map(dist_.begin(), index))
                                        .rank_map(boost::make_iterator_property_map(rank_.begin(), index))
                                        .color_map(boost::make_iterator_property_map(color_.begin(), index)));
            }
            catch (const FoundGoal &)
            {
                // Extract the path as our A* does, so that both sides deliver the same result.
                std::vector<int> path;
                for (CsrVertex v = static_cast<CsrVertex>(goal); v != static_cast<CsrVertex>(start); v = pred_[v])
                    path.push_back(static_cast<int>(v));
                path.push_back(start);
                std::reverse(path.begin(), path.end());
                benchmark::DoNotOptimize(path.data());
                return {dist_[goal], examined};
            }
            return {search::INFINITE_COST, examined};
        }

        std::size_t numEdges() const
        {
            return boost::num_edges(graph_);
        }

    private:
        double buildSeconds_{0.0};
        CsrGraph graph_;
        std::vector<CsrVertex> pred_;
        std::vector<double> dist_;
        std::vector<double> rank_;
        std::vector<boost::default_color_type> color_;
    };

    // ------------------------------------------------------------------------------------------------
    // Boost.Graph on an implicit lattice: what a user writes when the lattice is too large (or changes
    // too often) to build a graph. An IncidenceGraph whose out_edges(u) are generated when asked (from
    // the same forEachSuccessor), and astar_search_no_init with hash-map property maps, so that a query
    // costs in proportion to what it touches (no O(N) graph, no O(N) initialisation).
    // ------------------------------------------------------------------------------------------------

    struct ImplicitEdge
    {
        std::uint32_t source{0};
        std::uint32_t target{0};
        double weight{0.0};
        bool operator==(const ImplicitEdge &o) const
        {
            return source == o.source && target == o.target;
        }
        bool operator!=(const ImplicitEdge &o) const
        {
            return !(*this == o);
        }
    };

    /** The graph object: the environment and a buffer for the out-edges of the vertex being expanded
     *  (breadth_first_visit walks one vertex's out-edges at a time). */
    template <class Env>
    struct ImplicitGraph
    {
        const Env *env;
        mutable std::vector<ImplicitEdge> buffer;
    };
}  // namespace

namespace boost
{
    template <class Env>
    struct graph_traits<ImplicitGraph<Env>>
    {
        using vertex_descriptor = std::uint32_t;
        using edge_descriptor = ImplicitEdge;
        using directed_category = directed_tag;
        using edge_parallel_category = disallow_parallel_edge_tag;
        using traversal_category = incidence_graph_tag;
        using out_edge_iterator = std::vector<ImplicitEdge>::const_iterator;
        using degree_size_type = std::size_t;
        using vertices_size_type = std::size_t;
        using edges_size_type = std::size_t;
        static vertex_descriptor null_vertex()
        {
            return std::numeric_limits<std::uint32_t>::max();
        }
    };
}  // namespace boost

namespace
{
    template <class Env>
    std::pair<std::vector<ImplicitEdge>::const_iterator, std::vector<ImplicitEdge>::const_iterator>
    out_edges(std::uint32_t u, const ImplicitGraph<Env> &g)
    {
        g.buffer.clear();
        g.env->forEachSuccessor(static_cast<int>(u), [&](int t, double c) {
            g.buffer.push_back({u, static_cast<std::uint32_t>(t), c});
        });
        return {g.buffer.cbegin(), g.buffer.cend()};
    }
    template <class Env>
    std::size_t out_degree(std::uint32_t u, const ImplicitGraph<Env> &g)
    {
        std::size_t n = 0;
        g.env->forEachSuccessor(static_cast<int>(u), [&](int, double) { ++n; });
        return n;
    }
    template <class Env>
    std::uint32_t source(const ImplicitEdge &e, const ImplicitGraph<Env> &)
    {
        return e.source;
    }
    template <class Env>
    std::uint32_t target(const ImplicitEdge &e, const ImplicitGraph<Env> &)
    {
        return e.target;
    }

    struct ImplicitWeightMap
    {
        using key_type = ImplicitEdge;
        using value_type = double;
        using reference = double;
        using category = boost::readable_property_map_tag;
    };
    inline double get(const ImplicitWeightMap &, const ImplicitEdge &e)
    {
        return e.weight;
    }

    /** Everything boost keeps per vertex, in one hash map keyed by state id. Absent = never reached:
     *  the property maps below then return the values astar_search would have initialised. */
    struct ImplicitVertex
    {
        double distance{std::numeric_limits<double>::infinity()};
        double rank{std::numeric_limits<double>::infinity()};
        std::uint32_t predecessor{0};
        boost::default_color_type color{boost::white_color};
        std::size_t index{0};  ///< dense index in discovery order (for boost's index_in_heap vector)
    };
    using ImplicitTable = std::unordered_map<std::uint32_t, ImplicitVertex>;

    /** A read/write property map over one field of ImplicitVertex, with a default for absent vertices. */
    template <class T, T ImplicitVertex::*Field>
    struct ImplicitFieldMap
    {
        using key_type = std::uint32_t;
        using value_type = T;
        using reference = T;
        using category = boost::read_write_property_map_tag;
        ImplicitTable *table;
        T absent;
    };
    template <class T, T ImplicitVertex::*Field>
    T get(const ImplicitFieldMap<T, Field> &m, std::uint32_t v)
    {
        const auto it = m.table->find(v);
        return it == m.table->end() ? m.absent : it->second.*Field;
    }
    template <class T, T ImplicitVertex::*Field>
    void put(const ImplicitFieldMap<T, Field> &m, std::uint32_t v, T value)
    {
        auto [it, inserted] = m.table->try_emplace(v);
        if (inserted)
            it->second.index = m.table->size() - 1;
        it->second.*Field = value;
    }
    /** Vertex index = discovery order, so boost's index_in_heap vector grows with the vertices a query
     *  touches instead of with the largest state id. */
    struct ImplicitIndexMap
    {
        using key_type = std::uint32_t;
        using value_type = std::size_t;
        using reference = std::size_t;
        using category = boost::readable_property_map_tag;
        ImplicitTable *table;
    };
    inline std::size_t get(const ImplicitIndexMap &m, std::uint32_t v)
    {
        auto [it, inserted] = m.table->try_emplace(v);
        if (inserted)
            it->second.index = m.table->size() - 1;
        return it->second.index;
    }

    class ImplicitGoalVisitor : public boost::default_astar_visitor
    {
    public:
        ImplicitGoalVisitor(std::uint32_t goal, std::size_t *examined) : goal_(goal), examined_(examined)
        {
        }
        template <class Graph>
        void examine_vertex(std::uint32_t u, const Graph &)
        {
            ++*examined_;
            if (u == goal_)
                throw FoundGoal{};
        }

    private:
        std::uint32_t goal_;
        std::size_t *examined_;
    };

    template <class Env>
    class BoostImplicitAStar
    {
    public:
        explicit BoostImplicitAStar(const Env &env) : graph_{&env, {}}
        {
        }
        /** Returns (cost, examined vertices); cost is infinite when the goal is not reached. */
        template <class H>
        std::pair<double, std::size_t> solve(int start, int goal, const H &h)
        {
            table_.clear();  // (keeps the buckets: a warm table, as a planner object would hold)
            std::size_t examined = 0;
            const double inf = std::numeric_limits<double>::infinity();
            using Dist = ImplicitFieldMap<double, &ImplicitVertex::distance>;
            using Rank = ImplicitFieldMap<double, &ImplicitVertex::rank>;
            using Pred = ImplicitFieldMap<std::uint32_t, &ImplicitVertex::predecessor>;
            using Color = ImplicitFieldMap<boost::default_color_type, &ImplicitVertex::color>;
            const Dist dist{&table_, inf};
            const Rank rank{&table_, inf};
            const Pred pred{&table_, 0};
            const Color color{&table_, boost::white_color};
            const auto s = static_cast<std::uint32_t>(start);
            // What astar_search does before astar_search_no_init, for the start only.
            put(pred, s, s);
            put(dist, s, 0.0);
            put(rank, s, h(start));
            auto heuristic = [&h](std::uint32_t v) { return h(static_cast<int>(v)); };
            try
            {
                boost::astar_search_no_init(graph_, s, heuristic, ImplicitGoalVisitor(static_cast<std::uint32_t>(goal), &examined),
                                            pred, rank, dist, ImplicitWeightMap{}, color, ImplicitIndexMap{&table_},
                                            std::less<double>(), boost::closed_plus<double>(inf), inf, 0.0);
            }
            catch (const FoundGoal &)
            {
                std::vector<int> path;
                for (std::uint32_t v = static_cast<std::uint32_t>(goal); v != s; v = get(pred, v))
                    path.push_back(static_cast<int>(v));
                path.push_back(start);
                std::reverse(path.begin(), path.end());
                benchmark::DoNotOptimize(path.data());
                return {get(dist, static_cast<std::uint32_t>(goal)), examined};
            }
            return {search::INFINITE_COST, examined};
        }

    private:
        ImplicitGraph<Env> graph_;
        ImplicitTable table_;
    };

    // ------------------------------------------------------------------------------------------------
    // Scenarios: maps, environments, search objects and the fixed query sets.
    // ------------------------------------------------------------------------------------------------

    struct Query
    {
        int map;
        int start;
        int goal;
        int gx, gy, gh;
        double cost;  ///< optimal cost (from a Dijkstra at setup)
    };

    struct Map2D
    {
        explicit Map2D(OccupancyGrid g) : grid(std::move(g)), env(grid), astar(env)
        {
        }
        /** The explicit boost graph, built on first use (outside any timed region). */
        BoostAStar &boostSearch()
        {
            if (!boost)
                boost = buildBoost(true);
            return *boost;
        }
        /** A fresh CSR graph of this map (for the per-query construction variant). */
        std::unique_ptr<BoostAStar> buildBoost(bool report = false) const
        {
            return std::make_unique<BoostAStar>(env, [this](int s) { return env.isFree(env.cellX(s), env.cellY(s)); },
                                                report);
        }
        OccupancyGrid grid;
        search::Grid2DEnvironment env;
        search::AStar<search::Grid2DEnvironment> astar;
        std::unique_ptr<BoostAStar> boost;
        BoostImplicitAStar<search::Grid2DEnvironment> implicit{env};
        int numQueries{0};  ///< queries of the scenario on this map
    };

    struct Scenario2D
    {
        int size{0};
        std::vector<std::unique_ptr<Map2D>> maps;
        std::vector<Query> queries;
    };

    Scenario2D makeScenario2D(int size, int numMaps, int queriesPerMap)
    {
        Scenario2D sc;
        sc.size = size;
        Rng rng(QUERY_SEED + size);
        for (std::uint64_t seed = 1; static_cast<int>(sc.maps.size()) < numMaps; ++seed)
        {
            if (seed > 1000)
                fail("no usable 2D maps of size " + std::to_string(size));
            auto grid = avin::grid::generateRandomRectangles(size, avin::grid::RandomRectanglesParams::gridWorld(size),
                                                             seed);
            const int cx = size / 2, cy = size / 2;
            if (grid.occupied(cx, cy))
                continue;  // the protocol starts at the centre
            auto m = std::make_unique<Map2D>(std::move(grid));
            const int start = m->env.stateId(cx, cy);
            m->astar.dijkstra(start);
            std::vector<int> reachable;
            for (int s = 0; s < m->env.numStates(); ++s)
                if (s != start && m->astar.cost(s) != search::INFINITE_COST)
                    reachable.push_back(s);
            if (static_cast<int>(reachable.size()) < size)
                continue;  // centre boxed in
            const int mapIndex = static_cast<int>(sc.maps.size());
            for (int k = 0; k < queriesPerMap; ++k)
            {
                const int goal = reachable[rng.uniformInt(0, static_cast<std::int64_t>(reachable.size()))];
                sc.queries.push_back({mapIndex, start, goal, m->env.cellX(goal), m->env.cellY(goal), 0,
                                      m->astar.cost(goal)});
                ++m->numQueries;
            }
            sc.maps.push_back(std::move(m));
        }
        return sc;
    }

    std::shared_ptr<const search::SE2LatticeGeometry> centauroGeometry()
    {
        static const auto geom =
            std::make_shared<const search::SE2LatticeGeometry>(avin::grid::Footprint::centauro(), 0.2);
        return geom;
    }

    struct MapSE2
    {
        explicit MapSE2(OccupancyGrid g) : grid(std::move(g)), env(grid, centauroGeometry()), astar(env)
        {
        }
        /** The explicit boost lattice graph (same validity: our forEachSuccessor), built on first use. */
        BoostAStar &boostSearch()
        {
            if (!boost)
                boost = buildBoost(true);
            return *boost;
        }
        /** A fresh CSR graph of this map (for the per-query construction variant). */
        std::unique_ptr<BoostAStar> buildBoost(bool report = false) const
        {
            return std::make_unique<BoostAStar>(
                env, [this](int s) { return env.poseValid(env.cellX(s), env.cellY(s), env.heading(s)); }, report);
        }
        OccupancyGrid grid;
        search::SE2LatticeEnvironment env;
        search::AStar<search::SE2LatticeEnvironment> astar;
        std::unique_ptr<BoostAStar> boost;
        BoostImplicitAStar<search::SE2LatticeEnvironment> implicit{env};
        int numQueries{0};  ///< queries of the scenario on this map
    };

    struct ScenarioSE2
    {
        int size{0};
        std::vector<std::unique_ptr<MapSE2>> maps;
        std::vector<Query> queries;
        std::vector<std::unique_ptr<search::SE2Heuristic>> dijkstraTurn;  ///< prebuilt, one per query
    };

    ScenarioSE2 makeScenarioSE2(int size, int numMaps, int queriesPerMap)
    {
        ScenarioSE2 sc;
        sc.size = size;
        Rng rng(QUERY_SEED + 7 * size);
        for (std::uint64_t seed = 1; static_cast<int>(sc.maps.size()) < numMaps; ++seed)
        {
            if (seed > 1000)
                fail("no usable SE(2) maps of size " + std::to_string(size));
            auto m = std::make_unique<MapSE2>(
                avin::grid::generateRandomRectangles(size, avin::grid::RandomRectanglesParams::se2World(size), seed));
            const int cx = size / 2, cy = size / 2;
            std::vector<int> headings;
            for (int h = 0; h < m->env.numHeadings(); ++h)
                if (m->env.poseValid(cx, cy, h))
                    headings.push_back(h);
            if (headings.empty())
                continue;
            const int start = m->env.stateId(cx, cy, headings[rng.uniformInt(0, static_cast<std::int64_t>(headings.size()))]);
            m->astar.dijkstra(start);
            std::vector<int> reachable;
            for (int s = 0; s < m->env.numStates(); ++s)
                if (s != start && m->astar.cost(s) != search::INFINITE_COST)
                    reachable.push_back(s);
            if (static_cast<int>(reachable.size()) < size * 16)
                continue;
            const int mapIndex = static_cast<int>(sc.maps.size());
            for (int k = 0; k < queriesPerMap; ++k)
            {
                const int goal = reachable[rng.uniformInt(0, static_cast<std::int64_t>(reachable.size()))];
                const Query q{mapIndex, start, goal, m->env.cellX(goal), m->env.cellY(goal), m->env.heading(goal),
                              m->astar.cost(goal)};
                sc.queries.push_back(q);
                ++m->numQueries;
                sc.dijkstraTurn.push_back(std::make_unique<search::SE2Heuristic>(
                    m->env, q.gx, q.gy, q.gh, search::SE2Heuristic::Kind::Dijkstra2DTurn));
            }
            sc.maps.push_back(std::move(m));
        }
        return sc;
    }

    // ------------------------------------------------------------------------------------------------
    // Benchmark plumbing
    // ------------------------------------------------------------------------------------------------

    /** Runs query i of a variant; returns the number of expansions; sets cost for validation. */
    using QueryFn = std::function<std::size_t(std::size_t i, double &cost)>;

    struct Measured
    {
        double medianUs{0}, meanUs{0}, bestMedianUs{0}, expPerQuery{0}, expPerSec{0}, bestExpPerSec{0};
        /// Mean per query from whole passes over the query set, one clock pair per pass: free of the
        /// per-query clock reads and of the timer's granularity on sub-microsecond queries.
        double passMeanUs{0};
        std::size_t samples{0};
    };
    std::map<std::string, Measured> g_results;
    double g_minTime = 0.5;  // seconds per benchmark, from --benchmark_min_time
    std::string g_filter;    // --benchmark_filter, applied to setup too

    /** Mirrors --benchmark_filter (a regex searched in the name; a leading '-' negates). */
    bool selected(const std::string &name)
    {
        if (g_filter.empty() || g_filter == "all" || g_filter == ".")
            return true;
        if (g_filter[0] == '-')
            return !std::regex_search(name, std::regex(g_filter.substr(1), std::regex::extended));
        return std::regex_search(name, std::regex(g_filter, std::regex::extended));
    }

    double median(std::vector<double> v)
    {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    }

    /** @p extraSeconds (empty or one per query) is added to each query's time: the amortised share of a
     *  per-map cost measured at setup. */
    void runQueries(benchmark::State &state, const std::string &name, std::size_t numQueries, const QueryFn &fn,
                    const std::vector<double> &extraSeconds)
    {
        std::vector<double> times;
        times.reserve(static_cast<std::size_t>(state.max_iterations));
        std::vector<double> best(numQueries, std::numeric_limits<double>::infinity());
        std::vector<std::size_t> queryExpansions(numQueries, 0);
        std::size_t i = 0, expansions = 0;
        double total = 0.0;
        for (auto _ : state)
        {
            double cost = 0.0;
            const std::size_t qi = i % numQueries;
            const auto t0 = Clock::now();
            const std::size_t e = fn(qi, cost);
            const auto t1 = Clock::now();
            benchmark::DoNotOptimize(cost);
            const double dt = seconds(t0, t1) + (extraSeconds.empty() ? 0.0 : extraSeconds[qi]);
            state.SetIterationTime(dt);
            times.push_back(dt);
            best[qi] = std::min(best[qi], dt);
            queryExpansions[qi] = e;
            expansions += e;
            total += dt;
            ++i;
        }
        Measured m;
        m.samples = i;
        m.medianUs = median(times) * 1e6;
        m.meanUs = total / static_cast<double>(i) * 1e6;
        m.expPerQuery = static_cast<double>(expansions) / static_cast<double>(i);
        m.expPerSec = total > 0 ? static_cast<double>(expansions) / total : 0.0;
        double bestTotal = 0.0, bestExp = 0.0;
        std::vector<double> bestRun;
        for (std::size_t q = 0; q < numQueries && q < i; ++q)
        {
            bestRun.push_back(best[q]);
            bestTotal += best[q];
            bestExp += static_cast<double>(queryExpansions[q]);
        }
        m.bestMedianUs = median(bestRun) * 1e6;
        if (getenv("AVIN_DUMP")) for (std::size_t q = 0; q < numQueries; ++q) std::fprintf(stderr, "DUMP %s %zu %.3f %zu\n", name.c_str(), q, best[q]*1e6, queryExpansions[q]);
        {
            // Whole passes, timed as a block, for about as long as the per-query loop ran.
            double extra = 0.0;
            for (const double e : extraSeconds)
                extra += e;
            const std::size_t passes = std::max<std::size_t>(1, i / std::max<std::size_t>(1, numQueries));
            double passTotal = 0.0;
            for (std::size_t p = 0; p < passes; ++p)
            {
                double cost = 0.0;
                const auto t0 = Clock::now();
                for (std::size_t q = 0; q < numQueries; ++q)
                    fn(q, cost);
                passTotal += seconds(t0, Clock::now());
                benchmark::DoNotOptimize(cost);
            }
            m.passMeanUs = (passTotal + extra * static_cast<double>(passes)) / static_cast<double>(passes * numQueries) * 1e6;
        }
        m.bestExpPerSec = bestTotal > 0 ? bestExp / bestTotal : 0.0;
        state.counters["median_us"] = m.medianUs;
        state.counters["best_median_us"] = m.bestMedianUs;
        state.counters["exp/query"] = m.expPerQuery;
        state.counters["exp/s"] = benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
        state.counters["best_exp/s"] = m.bestExpPerSec;
        g_results[name] = m;
    }

    /** Runs every query once (warm-up, and validation against the setup costs) and registers the benchmark
     *  with enough whole passes over the query set to fill g_minTime. */
    void registerVariant(const std::string &name, const std::vector<Query> &queries, QueryFn fn, bool checkCost = true,
                         std::vector<double> extraSeconds = {})
    {
        if (!selected(name))
            return;
        const auto t0 = Clock::now();
        for (std::size_t i = 0; i < queries.size(); ++i)
        {
            double cost = 0.0;
            fn(i, cost);
            if (checkCost && std::abs(cost - queries[i].cost) > COST_TOL)
                fail(name + ": query " + std::to_string(i) + " cost " + std::to_string(cost) + ", expected " +
                     std::to_string(queries[i].cost));
        }
        const double pass = std::max(seconds(t0, Clock::now()), 1e-9);
        const auto passes = static_cast<benchmark::IterationCount>(std::clamp(std::ceil(g_minTime / pass), 1.0, 10000.0));
        const std::size_t n = queries.size();
        benchmark::RegisterBenchmark(name.c_str(), [name, n, fn, extraSeconds](benchmark::State &st) {
            runQueries(st, name, n, fn, extraSeconds);
        })
            ->UseManualTime()
            ->Iterations(passes * static_cast<benchmark::IterationCount>(n))
            ->Unit(benchmark::kMicrosecond);
    }

    // boost variants (see the file comment of docs/PERFORMANCE_search.md):
    //   boost/                  CSR graph built once per map at setup; the query time is the search only
    //   boost_amortised/        the same searches, plus the map's CSR build time / the queries on that map
    //   boost_build_per_query/  CSR graph built inside every query (a map that changes per query); 32 only
    //   boost_implicit/         no graph: out-edges generated on demand, astar_search_no_init, hash maps
    const std::vector<std::string> VARIANTS_2D = {
        "ours/octile",           "boost/octile",        "boost_amortised/octile", "boost_build_per_query/octile",
        "boost_implicit/octile", "boost/start_is_goal", "ours/start_is_goal", "env_build/grid2d"};
    const std::vector<std::string> VARIANTS_SE2 = {"ours/octile_turn",
                                                   "boost/octile_turn",
                                                   "boost_amortised/octile_turn",
                                                   "boost_build_per_query/octile_turn",
                                                   "boost_implicit/octile_turn",
                                                   "ours/dijkstra2d_turn",
                                                   "ours/dijkstra2d_turn_prebuilt",
                                                   "boost/dijkstra2d_turn_prebuilt",
                                                   "boost_amortised/dijkstra2d_turn_prebuilt",
                                                   "boost_implicit/dijkstra2d_turn_prebuilt",
                                                   "heuristic_build/dijkstra2d_turn",
                                                   "ours/dijkstra2d_turn_lazy",
                                                   "ours/footprint2d_turn",
                                                   "ours/footprint2d_turn_lazy",
                                                   "boost/start_is_goal",
                                                   "ours/start_is_goal",
                                                   "env_build/lattice"};
    /** Maps up to this many states also get the boost_build_per_query variant (a CSR build per query). */
    constexpr int PER_QUERY_BUILD_MAX_STATES = 20000;

    /** CSR build time of a map: the best of a few builds on small maps (noise), one build on large ones. */
    template <class Map>
    double csrBuildSeconds(Map &m)
    {
        double best = m.boostSearch().buildSeconds();
        if (m.env.numStates() < 100000)
            for (int k = 0; k < 4; ++k)
                best = std::min(best, m.buildBoost()->buildSeconds());
        return best;
    }

    /** Per query: its map's CSR build time divided by the number of queries on that map. */
    template <class Scenario>
    std::vector<double> amortisedBuild(Scenario &sc)
    {
        std::vector<double> perMap;
        for (auto &m : sc.maps)
            perMap.push_back(csrBuildSeconds(*m) / std::max(1, m->numQueries));
        std::vector<double> out;
        for (const auto &q : sc.queries)
            out.push_back(perMap[static_cast<std::size_t>(q.map)]);
        return out;
    }

    /** start == goal: the fixed cost of a query (boost: initialising every vertex, then one throw). */
    template <class Scenario>
    void registerOverhead(const std::string &prefix, Scenario &sc)
    {
        registerVariant(
            prefix + "ours/start_is_goal", sc.queries,
            [&sc](std::size_t i, double &cost) {
                const Query &q = sc.queries[i];
                const auto r = sc.maps[q.map]->astar.solve(q.start, q.start, search::ZeroHeuristic{});
                cost = r.cost;
                return r.stats.expansions;
            },
            /*checkCost=*/false);
        registerVariant(
            prefix + "boost/start_is_goal", sc.queries,
            [&sc](std::size_t i, double &cost) {
                const Query &q = sc.queries[i];
                const auto r = sc.maps[q.map]->boostSearch().solve(q.start, q.start, search::ZeroHeuristic{});
                cost = r.first;
                return r.second;
            },
            /*checkCost=*/false);
    }

    /** Whether any variant of a scenario (optionally only those containing @p part) passes the filter. */
    bool anySelected(const std::string &prefix, const std::vector<std::string> &variants, const std::string &part = "")
    {
        for (const auto &v : variants)
            if (v.find(part) != std::string::npos && selected(prefix + v))
                return true;
        return false;
    }

    void register2D(Scenario2D &sc)
    {
        const std::string prefix = "2D/" + std::to_string(sc.size) + "/";
        registerVariant(prefix + "ours/octile", sc.queries, [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            Map2D &m = *sc.maps[q.map];
            const auto r = m.astar.solve(q.start, q.goal, search::OctileHeuristic2D{&m.env, q.gx, q.gy});
            cost = r.cost;
            return r.stats.expansions;
        });
        if (anySelected(prefix, VARIANTS_2D, "boost/"))
            for (auto &m : sc.maps)
                m->boostSearch();  // graph construction is setup, not query time
        auto boostOctile = [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            Map2D &m = *sc.maps[q.map];
            const search::OctileHeuristic2D h{&m.env, q.gx, q.gy};
            const auto r = m.boostSearch().solve(q.start, q.goal, h);
            cost = r.first;
            return r.second;
        };
        registerVariant(prefix + "boost/octile", sc.queries, boostOctile);
        if (selected(prefix + "boost_amortised/octile"))
            registerVariant(prefix + "boost_amortised/octile", sc.queries, boostOctile, true, amortisedBuild(sc));
        if (sc.maps.front()->env.numStates() <= PER_QUERY_BUILD_MAX_STATES)
            registerVariant(prefix + "boost_build_per_query/octile", sc.queries, [&sc](std::size_t i, double &cost) {
                const Query &q = sc.queries[i];
                const Map2D &m = *sc.maps[q.map];
                const search::OctileHeuristic2D h{&m.env, q.gx, q.gy};
                const auto r = m.buildBoost()->solve(q.start, q.goal, h);
                cost = r.first;
                return r.second;
            });
        registerVariant(prefix + "boost_implicit/octile", sc.queries, [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            Map2D &m = *sc.maps[q.map];
            const search::OctileHeuristic2D h{&m.env, q.gx, q.gy};
            const auto r = m.implicit.solve(q.start, q.goal, h);
            cost = r.first;
            return r.second;
        });
        registerVariant(
            prefix + "env_build/grid2d", sc.queries,
            [&sc](std::size_t i, double &cost) {
                const Map2D &m = *sc.maps[sc.queries[i].map];
                const search::Grid2DEnvironment env(m.grid);
                benchmark::DoNotOptimize(&env);
                cost = env.numStates();
                return std::size_t{0};
            },
            /*checkCost=*/false);
        registerOverhead(prefix, sc);
    }

    void registerSE2(ScenarioSE2 &sc)
    {
        using Kind = search::SE2Heuristic::Kind;
        const std::string prefix = "SE2/" + std::to_string(sc.size) + "/";
        if (anySelected(prefix, VARIANTS_SE2, "boost/"))
            for (auto &m : sc.maps)
                m->boostSearch();
        registerVariant(prefix + "ours/octile_turn", sc.queries, [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            MapSE2 &m = *sc.maps[q.map];
            const search::SE2Heuristic h(m.env, q.gx, q.gy, q.gh, Kind::OctileTurn);
            const auto r = m.astar.solve(q.start, q.goal, h);
            cost = r.cost;
            return r.stats.expansions;
        });
        auto boostOctileTurn = [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            MapSE2 &m = *sc.maps[q.map];
            const search::SE2Heuristic h(m.env, q.gx, q.gy, q.gh, Kind::OctileTurn);
            const auto r = m.boostSearch().solve(q.start, q.goal, h);
            cost = r.first;
            return r.second;
        };
        registerVariant(prefix + "boost/octile_turn", sc.queries, boostOctileTurn);
        std::vector<double> amortised;
        if (anySelected(prefix, VARIANTS_SE2, "boost_amortised/"))
            amortised = amortisedBuild(sc);
        if (selected(prefix + "boost_amortised/octile_turn"))
            registerVariant(prefix + "boost_amortised/octile_turn", sc.queries, boostOctileTurn, true, amortised);
        if (sc.maps.front()->env.numStates() <= PER_QUERY_BUILD_MAX_STATES)
            registerVariant(prefix + "boost_build_per_query/octile_turn", sc.queries, [&sc](std::size_t i, double &cost) {
                const Query &q = sc.queries[i];
                const MapSE2 &m = *sc.maps[q.map];
                const search::SE2Heuristic h(m.env, q.gx, q.gy, q.gh, Kind::OctileTurn);
                const auto r = m.buildBoost()->solve(q.start, q.goal, h);
                cost = r.first;
                return r.second;
            });
        registerVariant(prefix + "boost_implicit/octile_turn", sc.queries, [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            MapSE2 &m = *sc.maps[q.map];
            const search::SE2Heuristic h(m.env, q.gx, q.gy, q.gh, Kind::OctileTurn);
            const auto r = m.implicit.solve(q.start, q.goal, h);
            cost = r.first;
            return r.second;
        });
        // The Dijkstra2D field is per goal: building it is part of a query ...
        registerVariant(prefix + "ours/dijkstra2d_turn", sc.queries, [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            MapSE2 &m = *sc.maps[q.map];
            const search::SE2Heuristic h(m.env, q.gx, q.gy, q.gh, Kind::Dijkstra2DTurn);
            const auto r = m.astar.solve(q.start, q.goal, h);
            cost = r.cost;
            return r.stats.expansions;
        });
        // The planners' way: the field searched lazily, towards the start, as the search asks for it;
        // and the footprint-aware relaxation (the world's move masks are built once, at setup).
        for (const auto &[variant, kind, evaluation] :
             {std::tuple{"ours/dijkstra2d_turn_lazy", Kind::Dijkstra2DTurn, search::SE2Heuristic::Evaluation::Lazy},
              std::tuple{"ours/footprint2d_turn", Kind::Footprint2DTurn, search::SE2Heuristic::Evaluation::Complete},
              std::tuple{"ours/footprint2d_turn_lazy", Kind::Footprint2DTurn, search::SE2Heuristic::Evaluation::Lazy}})
        {
            if (!selected(prefix + variant))
                continue;
            for (auto &m : sc.maps)
                m->env.footprintMoveMasks();
            const Kind k = kind;
            const auto e = evaluation;
            registerVariant(prefix + variant, sc.queries, [&sc, k, e](std::size_t i, double &cost) {
                const Query &q = sc.queries[i];
                MapSE2 &m = *sc.maps[q.map];
                const search::SE2Heuristic h(m.env, q.gx, q.gy, q.gh, k, {}, e, q.start);
                const auto r = m.astar.solve(q.start, q.goal, h);
                cost = r.cost;
                return r.stats.expansions;
            });
        }
        // ... but show the search alone too (the same heuristic, built at setup), and the build alone.
        registerVariant(prefix + "ours/dijkstra2d_turn_prebuilt", sc.queries, [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            const auto r = sc.maps[q.map]->astar.solve(q.start, q.goal, *sc.dijkstraTurn[i]);
            cost = r.cost;
            return r.stats.expansions;
        });
        auto boostDijkstraTurn = [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            const auto r = sc.maps[q.map]->boostSearch().solve(q.start, q.goal, *sc.dijkstraTurn[i]);
            cost = r.first;
            return r.second;
        };
        registerVariant(prefix + "boost/dijkstra2d_turn_prebuilt", sc.queries, boostDijkstraTurn);
        if (selected(prefix + "boost_amortised/dijkstra2d_turn_prebuilt"))
            registerVariant(prefix + "boost_amortised/dijkstra2d_turn_prebuilt", sc.queries, boostDijkstraTurn, true,
                            amortised);
        registerVariant(prefix + "boost_implicit/dijkstra2d_turn_prebuilt", sc.queries, [&sc](std::size_t i, double &cost) {
            const Query &q = sc.queries[i];
            const auto r = sc.maps[q.map]->implicit.solve(q.start, q.goal, *sc.dijkstraTurn[i]);
            cost = r.first;
            return r.second;
        });
        registerVariant(
            prefix + "heuristic_build/dijkstra2d_turn", sc.queries,
            [&sc](std::size_t i, double &cost) {
                const Query &q = sc.queries[i];
                MapSE2 &m = *sc.maps[q.map];
                const search::SE2Heuristic h(m.env, q.gx, q.gy, q.gh, Kind::Dijkstra2DTurn);
                cost = h(q.start);
                return std::size_t{0};
            },
            /*checkCost=*/false);
        // The environment itself (per map, not per query: the validity words of every state).
        registerVariant(
            prefix + "env_build/lattice", sc.queries,
            [&sc](std::size_t i, double &cost) {
                const MapSE2 &m = *sc.maps[sc.queries[i].map];
                const search::SE2LatticeEnvironment env(m.grid, centauroGeometry());
                benchmark::DoNotOptimize(&env);
                cost = env.numStates();
                return std::size_t{0};
            },
            /*checkCost=*/false);
        registerOverhead(prefix, sc);
    }

    // ------------------------------------------------------------------------------------------------
    // Summary
    // ------------------------------------------------------------------------------------------------

    const Measured *find(const std::string &name)
    {
        const auto it = g_results.find(name);
        return it == g_results.end() ? nullptr : &it->second;
    }

    void printSummary()
    {
        if (g_results.empty())
            return;
        std::printf("\n=== bench_search summary: per query; boost* = boost::astar_search (see the variants in the source) ===\n");
        std::printf("%-40s %10s %10s %10s %10s %10s %8s %8s\n", "benchmark", "median_us", "best_med", "mean_us",
                    "pass_mean", "exp/query", "Mexp/s", "best_M/s");
        for (const auto &[name, m] : g_results)
            std::printf("%-40s %10.2f %10.2f %10.2f %10.2f %10.0f %8.2f %8.2f\n", name.c_str(), m.medianUs,
                        m.bestMedianUs, m.meanUs, m.passMeanUs, m.expPerQuery, m.expPerSec / 1e6, m.bestExpPerSec / 1e6);
        std::printf("\nratio boost/ours (> 1: ours faster)      %10s %10s %10s %10s\n", "median", "best_med", "mean",
                    "pass_mean");
        for (const auto &[name, m] : g_results)
        {
            // <scenario>/<boost variant>/<heuristic> against <scenario>/ours/<heuristic>
            const auto pos = name.find("/boost");
            if (pos == std::string::npos)
                continue;
            const auto slash = name.find('/', pos + 1);
            if (slash == std::string::npos)
                continue;
            const std::string variant = name.substr(pos + 1, slash - pos - 1);
            const std::string tail = name.substr(slash + 1);
            const Measured *ours = find(name.substr(0, pos) + "/ours/" + tail);
            if (!ours)
                continue;
            const double r = m.medianUs / ours->medianUs;
            const bool overhead = tail == "start_is_goal";  // fixed cost only: no target
            std::printf("%-40s %10.2f %10.2f %10.2f %10.2f  %s\n", (name.substr(0, pos) + " " + tail + " " + variant).c_str(),
                        r, m.bestMedianUs / ours->bestMedianUs, m.meanUs / ours->meanUs, m.passMeanUs / ours->passMeanUs,
                        overhead ? "(fixed per-query cost)" : r >= 5.0 ? "target >= 5x: met" : "target >= 5x: MISSED");
        }
        std::printf("\ntargets (median over all samples)\n");
        auto target = [](const std::string &what, double value, double limit, bool atMost) {
            const bool ok = atMost ? value <= limit : value >= limit;
            std::printf("  %-52s %10.3f %s %7.3f  %s\n", what.c_str(), value, atMost ? "<=" : ">=", limit,
                        ok ? "met" : "MISSED");
        };
        if (const Measured *m = find("2D/32/ours/octile"))
            target("2D/32/ours/octile median [us]", m->medianUs, 20.0, true);
        for (const char *h : {"octile_turn", "dijkstra2d_turn", "dijkstra2d_turn_prebuilt"})
        {
            const std::string n = std::string("SE2/32/ours/") + h;
            if (const Measured *m = find(n))
                target(n + " median [ms]", m->medianUs / 1e3, 0.2, true);
        }
        for (const auto &[name, m] : g_results)
            if (name.rfind("SE2/", 0) == 0 && name.find("/ours/") != std::string::npos &&
                name.find("start_is_goal") == std::string::npos)
                target(name + " [M exp/s]", m.expPerSec / 1e6, 3.0, false);
    }
}  // namespace

int main(int argc, char **argv)
{
#if defined(__GLIBC__)
    // Keep freed memory in the process (no heap trimming; mmap only above 32 MiB). Otherwise whether a
    // freed block sits at the top of the heap decides whether the next allocation of the same size
    // page-faults again: on this project's VM a page fault costs ~10 us, and a boost CSR build of a
    // 32x32x16 lattice took 0.4 ms or 5-10 ms depending on the heap layout. Applies to both sides.
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
#endif
    int queries = 64;  // per scenario
    std::vector<char *> args;
    for (int i = 0; i < argc; ++i)
    {
        const std::string a = argv[i];
        if (a.rfind("--avin_queries=", 0) == 0)
        {
            queries = std::max(1, std::atoi(a.c_str() + 15));
            continue;
        }
        // The library's own flags, read here as well: they steer the setup.
        if (a.rfind("--benchmark_min_time=", 0) == 0)
            g_minTime = std::atof(a.c_str() + 21);
        if (a.rfind("--benchmark_filter=", 0) == 0)
            g_filter = a.substr(19);
        args.push_back(argv[i]);
    }
    int n = static_cast<int>(args.size());
    benchmark::Initialize(&n, args.data());
    if (benchmark::ReportUnrecognizedArguments(n, args.data()))
        return 1;

    const auto t0 = Clock::now();
    // Scenarios: (side, number of maps); the queries are spread evenly over the maps.
    std::vector<std::unique_ptr<Scenario2D>> s2d;
    std::vector<std::unique_ptr<ScenarioSE2>> sse2;
    for (auto [size, maps] : {std::pair{32, 16}, {1024, 4}})
    {
        maps = std::min(maps, queries);
        if (anySelected("2D/" + std::to_string(size) + "/", VARIANTS_2D))
            s2d.push_back(std::make_unique<Scenario2D>(makeScenario2D(size, maps, std::max(1, queries / maps))));
    }
    for (auto [size, maps] : {std::pair{32, 16}, {128, 4}, {256, 2}})
    {
        maps = std::min(maps, queries);
        if (anySelected("SE2/" + std::to_string(size) + "/", VARIANTS_SE2))
            sse2.push_back(std::make_unique<ScenarioSE2>(makeScenarioSE2(size, maps, std::max(1, queries / maps))));
    }
    for (auto &sc : s2d)
        register2D(*sc);
    for (auto &sc : sse2)
        registerSE2(*sc);
    std::fprintf(stderr, "bench_search: setup and validation (every query: ours == boost == Dijkstra) took %.1f s\n",
                 seconds(t0, Clock::now()));

    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    printSummary();
    return 0;
}
