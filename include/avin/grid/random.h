#pragma once
// A small, portable, seedable random number generator. std::uniform_int_distribution differs between
// standard libraries; this one gives the same numbers for the same seed everywhere.
#include <cstdint>

namespace avin::grid
{
    /** xoshiro256** seeded through splitmix64. */
    class Rng
    {
    public:
        explicit Rng(std::uint64_t seed)
        {
            for (auto &s : s_)
                s = splitmix64(seed);
        }
        /** Seed for item @p index of a stream: lets parallel workers draw independent, reproducible streams. */
        static std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index)
        {
            std::uint64_t x = seed ^ (0x9E3779B97F4A7C15ULL * (index + 1));
            return splitmix64(x);
        }
        std::uint64_t next()
        {
            const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
            const std::uint64_t t = s_[1] << 17;
            s_[2] ^= s_[0];
            s_[3] ^= s_[1];
            s_[1] ^= s_[2];
            s_[0] ^= s_[3];
            s_[2] ^= t;
            s_[3] = rotl(s_[3], 45);
            return result;
        }
        /** Uniform integer in [lo, hi) (hi > lo), unbiased (rejection). */
        std::int64_t uniformInt(std::int64_t lo, std::int64_t hi)
        {
            const std::uint64_t range = static_cast<std::uint64_t>(hi - lo);
            const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
            std::uint64_t x;
            do
                x = next();
            while (x >= limit);
            return lo + static_cast<std::int64_t>(x % range);
        }
        /** Uniform double in [0, 1). */
        double uniform01()
        {
            return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
        }

    private:
        static std::uint64_t rotl(std::uint64_t x, int k)
        {
            return (x << k) | (x >> (64 - k));
        }
        static std::uint64_t splitmix64(std::uint64_t &x)
        {
            std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
            z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
            z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
            return z ^ (z >> 31);
        }
        std::uint64_t s_[4];
    };
}  // namespace avin::grid
