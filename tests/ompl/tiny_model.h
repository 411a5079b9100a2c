#pragma once
// Test fixture shared by the OMPL tests of the learned planners: a tiny untrained AVIN-2D model
// (16 x 16 windows) and its value calibration, and a tiny untrained AVIN-SE2 model (16 x 16, 16
// orientations), written once to temporary files.
#include <filesystem>
#include <string>

#include "avin/data/dataset.h"
#include "avin/learning/model.h"
#include "avin/learning/value_map.h"

namespace avin_test
{
    struct TinyModel
    {
        std::string model, calibration, foreignModel, se2Model;
        TinyModel()
        {
            namespace learning = avin::learning;
            const auto dir = std::filesystem::temp_directory_path();
            model = (dir / "avin_ompl_test_tiny.pt").string();
            calibration = model + ".calib.json";
            foreignModel = (dir / "avin_ompl_test_tiny_other.pt").string();
            se2Model = (dir / "avin_ompl_test_tiny_se2.pt").string();
            learning::Model::create(learning::NetworkConfig::defaults(learning::NetworkConfig::Arch::AVINSE2, 16), 5)
                .save(se2Model);
            const auto config = learning::NetworkConfig::defaults(learning::NetworkConfig::Arch::AVIN2D, 16);
            const auto m = learning::Model::create(config, 3);
            m.save(model);
            learning::Model::create(config, 4).save(foreignModel);
            avin::data::GenerateOptions g;
            g.size = 16;
            g.numEnvironments = 6;
            g.threads = 1;
            auto cal = learning::ValueCalibration::fit(m, avin::data::generateDataset(g), 6, 8);
            cal.setModelDigest(learning::ValueCalibration::fileDigest(model));
            cal.save(calibration);
        }
    };
    inline const TinyModel &tinyModel()
    {
        static const TinyModel t;
        return t;
    }
}  // namespace avin_test
