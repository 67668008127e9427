// Regression images: each folder under tests/regression/cases/ holds a workspace.json, the
// reference images its ImageWriters must reproduce (reference/<writer id>.png) and a
// tolerance.json whose every non-zero tolerance carries a "reason". The test renders the
// workspace through the real engine into a temporary folder and compares 8-bit sRGB channels.
//
// To (re)make the references after an intended change:
//   STRATA_UPDATE_REFERENCES=1 build/tests/regression/strata_regression_tests

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "hybrid/hybrid_module.h"
#include "io/image_io.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> caseNames() {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(STRATA_REGRESSION_DIR)) {
        if (fs::exists(entry.path() / "workspace.json"))
            names.push_back(entry.path().filename());
    }
    std::sort(names.begin(), names.end());
    return names;
}

class Regression : public ::testing::TestWithParam<std::string> {};

TEST_P(Regression, MatchesReference) {
    const fs::path dir = fs::path(STRATA_REGRESSION_DIR) / GetParam();
    std::ifstream toleranceFile(dir / "tolerance.json");
    ASSERT_TRUE(toleranceFile) << "missing " << dir / "tolerance.json";
    const Json tolerance = Json::parse(toleranceFile);
    const double maxTolerance = tolerance.at("max").get<double>();
    const double meanTolerance = tolerance.at("mean").get<double>();
    if (maxTolerance > 0 || meanTolerance > 0) {
        ASSERT_TRUE(tolerance.contains("reason") && !tolerance["reason"].get<std::string>().empty())
            << "a non-zero tolerance needs a reason";
    }

    ProcessorFactory factory;
    registerHybridModule(factory);
    Network network;
    Workspace::load(network, factory, dir / "workspace.json");
    const fs::path out = fs::temp_directory_path() / ("strata_regression_" + GetParam());
    fs::remove_all(out);
    fs::create_directories(out);
    network.outputPlaces().setDirectory(out);
    std::vector<std::string> writers;
    for (const auto& p : network.processors()) {
        if (p->info().identifier == "ImageWriter") {
            writers.push_back(p->identifier());
        }
    }
    ASSERT_FALSE(writers.empty());
    network.compile().run();

    const bool update = std::getenv("STRATA_UPDATE_REFERENCES") != nullptr;
    for (const auto& id : writers) {
        SCOPED_TRACE(id);
        const fs::path rendered = out / (id + ".png");
        const fs::path reference = dir / "reference" / (id + ".png");
        if (update) {
            fs::create_directories(reference.parent_path());
            fs::copy_file(rendered, reference, fs::copy_options::overwrite_existing);
            continue;
        }
        ASSERT_TRUE(fs::exists(reference))
            << "no reference " << reference << " (run with STRATA_UPDATE_REFERENCES=1)";
        const Image a = readImage(rendered.string());
        const Image b = readImage(reference.string());
        ASSERT_EQ(a.width, b.width);
        ASSERT_EQ(a.height, b.height);
        // Compare in the file's own 8-bit sRGB steps, where a difference of 1 is one grey level.
        auto encode = [](float linear) {
            const float c = std::clamp(linear, 0.0f, 1.0f);
            const float srgb =
                c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1 / 2.4f) - 0.055f;
            return std::round(srgb * 255.0f);
        };
        double maxDiff = 0, sum = 0;
        int worstX = 0, worstY = 0;
        for (int y = 0; y < a.height; ++y) {
            for (int x = 0; x < a.width; ++x) {
                for (int k = 0; k < 3; ++k) {
                    const double d = std::abs(encode(a.at(x, y)[k]) - encode(b.at(x, y)[k]));
                    sum += d;
                    if (d > maxDiff) {
                        maxDiff = d;
                        worstX = x;
                        worstY = y;
                    }
                }
            }
        }
        const double mean = sum / (3.0 * a.width * a.height);
        EXPECT_LE(maxDiff, maxTolerance) << "worst pixel " << worstX << "," << worstY;
        EXPECT_LE(mean, meanTolerance);
    }
    fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Cases, Regression, ::testing::ValuesIn(caseNames()),
                         [](const auto& row) { return row.param; });

}  // namespace
}  // namespace strata
