#include "avin/data/dataset.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "avin/grid/atomic_file.h"
#include "avin/grid/error.h"
#include "avin/grid/generators.h"
#include "avin/grid/input_file.h"
#include "avin/grid/random.h"
#include "avin/search/astar.h"
#include "avin/search/grid2d.h"
#include "avin/search/se2_lattice.h"

namespace avin::data
{
    using grid::OccupancyGrid;
    using grid::Rng;

    const char *kindName(DatasetKind k)
    {
        switch (k)
        {
            case DatasetKind::Grid2D:
                return "grid2d";
            case DatasetKind::Maze2D:
                return "maze2d";
            case DatasetKind::SE2:
                return "se2";
        }
        return "?";
    }

    DatasetKind parseKind(const std::string &name)
    {
        for (auto k : {DatasetKind::Grid2D, DatasetKind::Maze2D, DatasetKind::SE2})
            if (name == kindName(k))
                return k;
        throw InputError("unknown dataset kind '" + name + "' (known: grid2d, maze2d, se2)");
    }

    std::size_t Dataset::numTasks() const
    {
        std::size_t n = 0;
        for (const auto &e : environments)
            n += e.tasks.size();
        return n;
    }

    std::string Dataset::identity() const
    {
        char sum[17];
        std::snprintf(sum, sizeof sum, "%016llx", static_cast<unsigned long long>(checksum));
        return std::string("kind=") + kindName(kind) + " size=" + std::to_string(size) +
               " corner_cutting=" + (cornerCutting ? "1" : "0") + " seed=" + std::to_string(seed) +
               " environments=" + std::to_string(environments.size()) + " checksum=" + sum;
    }

    namespace
    {
        constexpr int MAX_ATTEMPTS = 1000;  // maps regenerated before giving up on an environment

        /** Goals drawn uniformly among reachable states; the expert path is the Dijkstra tree's. */
        template <class Env, class DecodeFn, class DrawFn>
        bool drawTasks(const Env &env, int startState, int tasks, Rng &rng, DecodeFn decode, DrawFn drawState,
                       Environment &out)
        {
            search::AStar<Env> dijkstra(env);
            dijkstra.dijkstra(startState);
            std::vector<int> reachable;
            for (int s = 0; s < env.numStates(); ++s)
                if (s != startState && dijkstra.isClosed(s))
                    reachable.push_back(s);
            if (static_cast<int>(reachable.size()) < tasks)
                return false;
            std::set<int> used;
            while (static_cast<int>(out.tasks.size()) < tasks)
            {
                const int g = drawState(reachable, rng);
                if (!used.insert(g).second)
                    continue;
                Task t;
                t.goal = decode(g);
                for (int s : dijkstra.pathTo(g))
                    t.path.push_back(decode(s));
                t.cost = dijkstra.cost(g);
                out.tasks.push_back(std::move(t));
            }
            return true;
        }
    }  // namespace

    namespace
    {
        std::shared_ptr<const search::SE2LatticeGeometry> datasetGeometry(const GenerateOptions &o)
        {
            if (o.kind != DatasetKind::SE2)
                return nullptr;
            return std::make_shared<search::SE2LatticeGeometry>(o.footprint, o.resolution, 16);
        }
    }  // namespace

    Environment generateEnvironment(const GenerateOptions &o, int index)
    {
        validateGenerateOptions(o);
        return generateEnvironment(o, index, datasetGeometry(o));
    }

    Environment generateEnvironment(const GenerateOptions &o, int index,
                                    const std::shared_ptr<const search::SE2LatticeGeometry> &geom)
    {
        validateGenerateOptions(o);
        if (o.kind == DatasetKind::SE2 && (!geom || geom->numHeadings() != 16))
            throw std::invalid_argument("generateEnvironment: an SE(2) dataset needs a 16-heading lattice geometry");
        Rng rng(Rng::deriveSeed(o.seed, static_cast<std::uint64_t>(index)));
        const int c = o.size / 2;
        auto pick = [](const std::vector<int> &v, Rng &r) { return v[static_cast<std::size_t>(r.uniformInt(0, static_cast<std::int64_t>(v.size())))]; };
        for (int attempt = 0; attempt < MAX_ATTEMPTS; ++attempt)
        {
            Environment env;
            const std::uint64_t mapSeed = rng.next();
            if (o.kind == DatasetKind::Grid2D)
                env.map = grid::generateRandomRectangles(o.size, grid::RandomRectanglesParams::gridWorld(o.size), mapSeed);
            else if (o.kind == DatasetKind::Maze2D)
                env.map = grid::generateMaze(o.size, o.corridorWidth, mapSeed);
            else
                env.map = grid::generateRandomRectangles(o.size, grid::RandomRectanglesParams::se2World(o.size), mapSeed);

            if (o.kind != DatasetKind::SE2)
            {
                env.map.set(c, c, false);  // the start cell is always free
                env.start = Pose{c, c, 0};
                const search::Grid2DEnvironment g(env.map, o.cornerCutting);
                auto decode = [&](int s) { return Pose{g.cellX(s), g.cellY(s), 0}; };
                if (drawTasks(g, g.stateId(c, c), o.tasksPerEnvironment, rng, decode, pick, env))
                    return env;
            }
            else
            {
                env.map.setFrame(o.resolution, 0.0, 0.0);
                const int h0 = static_cast<int>(rng.uniformInt(0, 16));
                // Clear the cells under the wheels at the start pose, so the start is valid.
                for (const auto &cell : geom->poseCells(h0))
                    if (env.map.inBounds(c + cell.dx, c + cell.dy))
                        env.map.set(c + cell.dx, c + cell.dy, false);
                env.start = Pose{c, c, h0};
                const search::SE2LatticeEnvironment lat(env.map, geom);
                if (!lat.poseValid(c, c, h0))
                    continue;  // footprint reaches outside the map
                auto decode = [&](int s) { return Pose{lat.cellX(s), lat.cellY(s), lat.heading(s)}; };
                if (drawTasks(lat, lat.stateId(c, c, h0), o.tasksPerEnvironment, rng, decode, pick, env))
                    return env;
            }
        }
        throw Error("generate: environment " + std::to_string(index) + ": no map with " +
                    std::to_string(o.tasksPerEnvironment) + " reachable goals after " + std::to_string(MAX_ATTEMPTS) +
                    " attempts");
    }

    void validateGenerateOptions(const GenerateOptions &o)
    {
        if (o.size < 8 || o.size > 1024 || o.size % 2 != 0)
            throw InputError("generate: size " + std::to_string(o.size) + " must be even and in 8..1024");
        if (o.numEnvironments < 0 || o.tasksPerEnvironment < 1 || o.tasksPerEnvironment > 1000)
            throw InputError("generate: need numEnvironments >= 0 and 1 <= tasksPerEnvironment <= 1000");
        if (o.cornerCutting && o.kind == DatasetKind::SE2)
            throw InputError("--corner-cutting", "", "applies to 2D datasets only (the SE(2) lattice checks the swept footprint)");
        const std::uint64_t bytes = estimateDatasetBytes(o);
        if (bytes > o.memoryLimitBytes)
            throw InputError("generate: " + std::to_string(o.numEnvironments) + " environments of " +
                             std::to_string(o.size) + "x" + std::to_string(o.size) + " need about " +
                             std::to_string(bytes >> 20) + " MiB, more than the limit of " +
                             std::to_string(o.memoryLimitBytes >> 20) + " MiB (generate fewer, or raise the limit)");
    }

    std::uint64_t estimateDatasetBytes(const GenerateOptions &o)
    {
        const std::uint64_t side = static_cast<std::uint64_t>(std::max(0, o.size));
        const std::uint64_t perTask = sizeof(Task) + 2 * side * sizeof(Pose);
        const std::uint64_t perEnvironment = sizeof(Environment) + side * side +
                                             static_cast<std::uint64_t>(std::max(0, o.tasksPerEnvironment)) * perTask;
        return static_cast<std::uint64_t>(std::max(0, o.numEnvironments)) * perEnvironment;
    }

    Dataset generateDataset(const GenerateOptions &o)
    {
        validateGenerateOptions(o);
        Dataset ds;
        ds.kind = o.kind;
        ds.size = o.size;
        ds.seed = o.seed;
        ds.numHeadings = o.kind == DatasetKind::SE2 ? 16 : 1;
        ds.resolution = o.kind == DatasetKind::SE2 ? o.resolution : 1.0;
        ds.footprint = o.kind == DatasetKind::SE2 ? o.footprint.name() : "";
        ds.cornerCutting = o.cornerCutting;
        ds.environments.resize(static_cast<std::size_t>(o.numEnvironments));
        int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        threads = std::max(1, std::min(threads, o.numEnvironments));
        const auto geometry = datasetGeometry(o);  // shared, read-only, by all workers
        std::atomic<int> next{0}, done{0};
        std::exception_ptr failure;
        std::mutex failureMutex;
        std::atomic<bool> failed{false};
        auto worker = [&]() {
            for (int i = next++; i < o.numEnvironments; i = next++)
            {
                try
                {
                    ds.environments[static_cast<std::size_t>(i)] = generateEnvironment(o, i, geometry);
                }
                catch (...)
                {
                    std::lock_guard<std::mutex> lock(failureMutex);
                    if (!failure)
                        failure = std::current_exception();
                    failed = true;
                    next = o.numEnvironments;
                }
                ++done;
            }
        };
        std::vector<std::thread> pool;
        for (int t = 1; t < threads; ++t)
            pool.emplace_back(worker);
        if (o.progress)
        {
            // Progress reporting happens on this thread; one worker less keeps the cores busy anyway.
            std::thread last(worker);
            auto lastReport = std::chrono::steady_clock::now();
            while (done < o.numEnvironments && !failed)
            {
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
                if (std::chrono::steady_clock::now() - lastReport > std::chrono::milliseconds(250))
                {
                    o.progress(done, o.numEnvironments);
                    lastReport = std::chrono::steady_clock::now();
                }
            }
            last.join();
        }
        else
            worker();
        for (auto &t : pool)
            t.join();
        if (failure)
            std::rethrow_exception(failure);
        if (o.progress)
            o.progress(o.numEnvironments, o.numEnvironments);
        return ds;
    }

    // ---------------------------------------------------------------- actions and costs

    std::vector<int> pathActions(const std::vector<Pose> &path, DatasetKind kind, int numHeadings)
    {
        std::vector<int> actions;
        for (std::size_t i = 1; i < path.size(); ++i)
        {
            const Pose &a = path[i - 1], &b = path[i];
            const int dx = b.x - a.x, dy = b.y - a.y;
            int act = -1;
            if (a.h == b.h)
                act = search::moveIndex2D(dx, dy);
            else if (kind == DatasetKind::SE2 && dx == 0 && dy == 0)
            {
                if ((a.h + 1) % numHeadings == b.h)
                    act = search::ACTION_TURN_LEFT;
                else if ((b.h + 1) % numHeadings == a.h)
                    act = search::ACTION_TURN_RIGHT;
            }
            if (act < 0)
                throw InputError("path", "step " + std::to_string(i), "poses are not one action apart");
            actions.push_back(act);
        }
        return actions;
    }

    double pathCost(const std::vector<Pose> &path, DatasetKind kind, int numHeadings, double turnCost)
    {
        double c = 0.0;
        for (int a : pathActions(path, kind, numHeadings))
            c += a < search::NUM_MOVES_2D ? search::moveCost2D(a) : turnCost;
        return c;
    }

    // ---------------------------------------------------------------- binary format

    namespace
    {
        constexpr char MAGIC[8] = {'A', 'V', 'I', 'N', 'D', 'A', 'T', 'A'};
        constexpr std::uint32_t VERSION = 1;
        /// Header flags (the u16 after numHeadings; files written before the flag had 0 there).
        constexpr std::uint16_t FLAG_CORNER_CUTTING = 1;
        constexpr std::uint64_t MAX_ENVIRONMENTS = 10'000'000;
        // Larger than any set this project generates (the SE(2) aggregate is ~0.5 GB); the bound
        // stops a device or a mistaken path from being read into memory.
        constexpr std::uintmax_t MAX_DATASET_BYTES = std::uintmax_t(8) << 30;


        class Writer
        {
        public:
            template <class T>
            void put(T v)
            {
                char b[sizeof(T)];
                std::memcpy(b, &v, sizeof(T));  // the format is little-endian; so are our targets
                buf_.append(b, sizeof(T));
            }
            void bytes(const void *p, std::size_t n)
            {
                buf_.append(static_cast<const char *>(p), n);
            }
            std::string &str()
            {
                return buf_;
            }

        private:
            std::string buf_;
        };

        class Reader
        {
        public:
            Reader(const std::string &path, const std::string &data, std::size_t end) : path_(path), d_(data), end_(end)
            {
            }
            template <class T>
            T get(const char *field)
            {
                need(sizeof(T), field);
                T v;
                std::memcpy(&v, d_.data() + pos_, sizeof(T));
                pos_ += sizeof(T);
                return v;
            }
            const char *take(std::size_t n, const char *field)
            {
                need(n, field);
                const char *p = d_.data() + pos_;
                pos_ += n;
                return p;
            }
            std::size_t remaining() const
            {
                return end_ - pos_;
            }
            std::size_t pos() const
            {
                return pos_;
            }
            [[noreturn]] void fail(const std::string &field, const std::string &what) const
            {
                throw InputError(path_, field + " (byte " + std::to_string(pos_) + ")", what);
            }

        private:
            void need(std::size_t n, const char *field) const
            {
                if (n > end_ - pos_)
                    fail(field, "file is truncated");
            }
            const std::string &path_;
            const std::string &d_;
            std::size_t end_;
            std::size_t pos_{0};
        };

        void putPose(Writer &w, const Pose &p)
        {
            w.put<std::int16_t>(static_cast<std::int16_t>(p.x));
            w.put<std::int16_t>(static_cast<std::int16_t>(p.y));
            w.put<std::int16_t>(static_cast<std::int16_t>(p.h));
        }
        Pose getPose(Reader &r, int size, int numHeadings, const char *field)
        {
            Pose p;
            p.x = r.get<std::int16_t>(field);
            p.y = r.get<std::int16_t>(field);
            p.h = r.get<std::int16_t>(field);
            if (p.x < 0 || p.y < 0 || p.x >= size || p.y >= size || p.h < 0 || p.h >= numHeadings)
                r.fail(field, "pose (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.h) +
                                  ") is outside the " + std::to_string(size) + "x" + std::to_string(size) + "x" +
                                  std::to_string(numHeadings) + " world");
            return p;
        }
    }  // namespace

    void saveDataset(const Dataset &ds, const std::string &path)
    {
        Writer w;
        w.bytes(MAGIC, 8);
        w.put<std::uint32_t>(VERSION);
        w.put<std::uint8_t>(static_cast<std::uint8_t>(ds.kind));
        w.put<std::uint8_t>(static_cast<std::uint8_t>(ds.numHeadings));
        w.put<std::uint16_t>(ds.cornerCutting ? FLAG_CORNER_CUTTING : 0);
        w.put<std::uint32_t>(static_cast<std::uint32_t>(ds.size));
        w.put<std::uint64_t>(ds.environments.size());
        w.put<double>(ds.resolution);
        w.put<std::uint64_t>(ds.seed);
        w.put<std::uint16_t>(static_cast<std::uint16_t>(ds.footprint.size()));
        w.bytes(ds.footprint.data(), ds.footprint.size());
        const std::size_t cells = static_cast<std::size_t>(ds.size) * static_cast<std::size_t>(ds.size);
        std::vector<std::uint8_t> bits((cells + 7) / 8);
        for (const auto &e : ds.environments)
        {
            if (e.map.width() != ds.size || e.map.height() != ds.size)
                throw Error("saveDataset: environment map is not " + std::to_string(ds.size) + "x" + std::to_string(ds.size));
            std::fill(bits.begin(), bits.end(), 0);
            const auto &d = e.map.data();
            for (std::size_t i = 0; i < cells; ++i)
                if (d[i])
                    bits[i / 8] |= static_cast<std::uint8_t>(1u << (i % 8));
            w.bytes(bits.data(), bits.size());
            putPose(w, e.start);
            w.put<std::uint16_t>(static_cast<std::uint16_t>(e.tasks.size()));
            for (const auto &t : e.tasks)
            {
                putPose(w, t.goal);
                w.put<double>(t.cost);
                w.put<std::uint32_t>(static_cast<std::uint32_t>(t.path.size()));
                for (const auto &p : t.path)
                    putPose(w, p);
            }
        }
        const std::uint64_t sum = datasetChecksum(w.str().data(), w.str().size());
        w.put<std::uint64_t>(sum);
        writeFileAtomic(path, w.str());
    }

    std::uint64_t datasetChecksum(const char *p, std::size_t n)
    {
        std::uint64_t h = 1469598103934665603ULL;
        for (std::size_t i = 0; i < n; ++i)
        {
            h ^= static_cast<unsigned char>(p[i]);
            h *= 1099511628211ULL;
        }
        return h;
    }

    Dataset loadDataset(const std::string &path)
    {
        const std::string data = readInputFile(path, "dataset file", MAX_DATASET_BYTES);
        if (data.size() < 8 || std::memcmp(data.data(), MAGIC, 8) != 0)
            throw InputError(path, "magic", "not an AVIN dataset file (expected 'AVINDATA' header)");
        if (data.size() < 8 + 8)
            throw InputError(path, "", "file is truncated");
        const std::size_t bodyEnd = data.size() - 8;
        std::uint64_t stored;
        std::memcpy(&stored, data.data() + bodyEnd, 8);
        Reader r(path, data, bodyEnd);
        r.take(8, "magic");
        const auto version = r.get<std::uint32_t>("version");
        if (version != VERSION)
            r.fail("version", "unsupported format version " + std::to_string(version) + " (this build reads " +
                                  std::to_string(VERSION) + ")");
        if (datasetChecksum(data.data(), bodyEnd) != stored)
            throw InputError(path, "checksum", "checksum mismatch: the file is corrupted or truncated");
        Dataset ds;
        ds.checksum = stored;
        const auto kind = r.get<std::uint8_t>("kind");
        if (kind < 1 || kind > 3)
            r.fail("kind", "unknown dataset kind " + std::to_string(kind));
        ds.kind = static_cast<DatasetKind>(kind);
        ds.numHeadings = r.get<std::uint8_t>("numHeadings");
        const int expectedHeadings = ds.kind == DatasetKind::SE2 ? 16 : 1;
        if (ds.numHeadings != expectedHeadings)
            r.fail("numHeadings", "is " + std::to_string(ds.numHeadings) + ", expected " + std::to_string(expectedHeadings));
        const auto flags = r.get<std::uint16_t>("flags");
        if (flags & ~FLAG_CORNER_CUTTING)
            r.fail("flags", "unknown flag bits " + std::to_string(flags & ~FLAG_CORNER_CUTTING) + " (this build knows bit 0, corner cutting)");
        ds.cornerCutting = (flags & FLAG_CORNER_CUTTING) != 0;
        if (ds.cornerCutting && ds.kind == DatasetKind::SE2)
            r.fail("flags", "corner cutting is set on an SE(2) dataset");
        const auto size = r.get<std::uint32_t>("size");
        if (size < 8 || size > 1024)
            r.fail("size", "map size " + std::to_string(size) + " outside 8..1024");
        ds.size = static_cast<int>(size);
        const auto numEnv = r.get<std::uint64_t>("numEnvironments");
        ds.resolution = r.get<double>("resolution");
        if (!std::isfinite(ds.resolution) || ds.resolution <= 0.0)
            r.fail("resolution", "must be positive and finite");
        ds.seed = r.get<std::uint64_t>("seed");
        const auto nameLen = r.get<std::uint16_t>("footprint");
        const char *name = r.take(nameLen, "footprint");
        ds.footprint.assign(name, nameLen);
        const std::size_t cells = static_cast<std::size_t>(size) * size;
        const std::size_t mapBytes = (cells + 7) / 8;
        // Each environment needs at least its map, start pose and task count: bound the count by the size.
        if (numEnv > MAX_ENVIRONMENTS || numEnv * (mapBytes + 8) > r.remaining())
            r.fail("numEnvironments", std::to_string(numEnv) + " environments do not fit in the file");
        ds.environments.resize(numEnv);
        for (std::uint64_t i = 0; i < numEnv; ++i)
        {
            auto &e = ds.environments[i];
            const std::string where = "environment " + std::to_string(i);
            const char *bits = r.take(mapBytes, "map");
            e.map = OccupancyGrid(ds.size, ds.size, ds.resolution);
            auto &d = e.map.data();
            for (std::size_t c = 0; c < cells; ++c)
                d[c] = (static_cast<unsigned char>(bits[c / 8]) >> (c % 8)) & 1u;
            e.start = getPose(r, ds.size, ds.numHeadings, "start");
            const auto nTasks = r.get<std::uint16_t>("numTasks");
            for (int t = 0; t < nTasks; ++t)
            {
                Task task;
                task.goal = getPose(r, ds.size, ds.numHeadings, "goal");
                task.cost = r.get<double>("cost");
                if (!std::isfinite(task.cost) || task.cost < 0.0)
                    r.fail(where + " task " + std::to_string(t), "cost must be finite and >= 0");
                const auto len = r.get<std::uint32_t>("pathLength");
                if (len < 1 || static_cast<std::uint64_t>(len) * 6 > r.remaining())
                    r.fail(where + " task " + std::to_string(t), "path length " + std::to_string(len) + " is invalid");
                task.path.reserve(len);
                for (std::uint32_t k = 0; k < len; ++k)
                    task.path.push_back(getPose(r, ds.size, ds.numHeadings, "path"));
                if (task.path.front() != e.start || task.path.back() != task.goal)
                    r.fail(where + " task " + std::to_string(t), "path does not run from the start to the goal");
                try
                {
                    pathActions(task.path, ds.kind, ds.numHeadings);
                }
                catch (const InputError &err)
                {
                    r.fail(where + " task " + std::to_string(t), err.what());
                }
                e.tasks.push_back(std::move(task));
            }
        }
        if (r.remaining() != 0)
            r.fail("end", std::to_string(r.remaining()) + " unexpected trailing bytes");
        return ds;
    }
}  // namespace avin::data
