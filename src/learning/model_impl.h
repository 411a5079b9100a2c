#pragma once
// Internal (includes Torch): what lies behind avin::learning::Model.
#include <torch/torch.h>

#include "avin/learning/model.h"
#include "networks.h"

namespace avin::learning
{
    struct Model::Impl
    {
        NetworkConfig config;
        PlanningNetwork net{nullptr};
        torch::Device device{torch::kCPU};
    };

    /** [B, 1, S, S] float tensors over the batch's buffers (no copy on CPU). */
    torch::Tensor occupancyTensor(data::WindowBatch &w, const torch::Device &device);
    torch::Tensor goalTensor(data::WindowBatch &w, const torch::Device &device);
    /** The start heading per window as int64 [B] for SE(2) networks; undefined for the 2D ones. */
    torch::Tensor headingTensor(const NetworkConfig &config, data::WindowBatch &w, const torch::Device &device);

    /** Writes / reads a network with its format tag and architecture into an archive. */
    void writeNetwork(torch::serialize::OutputArchive &archive, const Model::Impl &impl);
    /** Throws avin::InputError naming @p source. */
    std::shared_ptr<Model::Impl> readNetwork(torch::serialize::InputArchive &archive, const std::string &source,
                                             const NetworkConfig *expected);
}  // namespace avin::learning
