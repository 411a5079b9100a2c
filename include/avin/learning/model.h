#pragma once
// A trained planning network (VIN, HVIN, AVIN-2D) behind a Torch-free interface (pimpl): the OMPL
// layer, the tools and users include this header without paying for <torch/torch.h>.
//
// Model files: a LibTorch archive holding a format tag, the architecture (NetworkConfig::describe())
// and the weights. Loading checks the tag and, when asked, the expected architecture, and names
// what was expected and what was found. A model card (JSON) travels beside it as <file>.json.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "avin/data/rollout.h"
#include "avin/learning/network_config.h"

namespace avin::learning
{
    class Model
    {
    public:
        /** A freshly initialised network (weights from @p seed). */
        static Model create(const NetworkConfig &config, std::uint64_t seed);
        /** Loads a model file. With @p expected, a different architecture or size is an error.
         *  Throws avin::InputError naming the file for missing, corrupted or foreign files. */
        static Model load(const std::string &path, const NetworkConfig *expected = nullptr);
        /** Writes the model file atomically. */
        void save(const std::string &path) const;

        const NetworkConfig &config() const;
        std::int64_t parameterCount() const;
        /** Intra-op threads for inference (1 is fastest for batch-1 rollouts). */
        static void setThreads(int threads);

        /** Logits [B x numActions] for a batch of windows (row-major into @p logits). */
        void logits(data::WindowBatch &windows, std::vector<float> &logits) const;
        /** Argmax action per window. */
        void act(data::WindowBatch &windows, std::vector<int> &actions) const;
        /** The network as a rollout policy. The Model must outlive the returned callback. */
        data::BatchPolicy policy() const;

        /** Internal: the implementation (torch module), for the trainer. */
        struct Impl;
        std::shared_ptr<Impl> impl() const
        {
            return impl_;
        }

    private:
        explicit Model(std::shared_ptr<Impl> impl) : impl_(std::move(impl))
        {
        }
        std::shared_ptr<Impl> impl_;
    };

    /** Peak resident set size of this process so far, in MiB (VmHWM). */
    double peakRssMiB();
}  // namespace avin::learning
