// The Khronos glTF-Validator test corpus: every asset the validator reports
// errors for is refused with a SceneError; every other one loads (or is
// refused for an unsupported required extension). Then the Khronos sample
// models and the shared scenes, which must load.
//
// Corpus location: $PHOTONMAP_GLTF_VALIDATOR_DIR, else
// PHOTONMAP_SHARED_DIR/external/gltf-validator; sample models likewise with
// $PHOTONMAP_GLTF_SAMPLES_DIR. A missing corpus skips its tests.
#include <photonmap/error.hpp>
#include <photonmap/scene.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

fs::path corpus_dir(const char* env, const char* sub) {
    if (const char* e = std::getenv(env); e && *e) return fs::u8path(e);
    return fs::path(PHOTONMAP_SHARED_DIR) / "external" / sub;
}

// MANIFEST.tsv: a header row naming the columns, then one asset per row.
std::vector<std::map<std::string, std::string>> read_manifest(const fs::path& file) {
    std::vector<std::map<std::string, std::string>> rows;
    std::ifstream in(file);
    std::string line;
    std::vector<std::string> header;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, '\t')) cells.push_back(cell);
        if (header.empty()) {
            header = cells;
            continue;
        }
        std::map<std::string, std::string> row;
        for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
        if (!row["path"].empty()) rows.push_back(std::move(row));
    }
    return rows;
}

struct Outcome {
    bool loaded = false;
    std::string error;          // SceneError message when refused
    std::size_t triangles = 0;
    double ms = 0.0;
};

// Loads a file; anything but success or a SceneError fails the test.
Outcome load(const fs::path& file, pm::LoadOptions options = {}) {
    Outcome out;
    const auto t0 = std::chrono::steady_clock::now();
    try {
        const auto scene = pm::Scene::load(file, options);
        out.loaded = true;
        out.triangles = scene->triangle_count();
    } catch (const pm::SceneError& e) {
        out.error = e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << file << ": not a SceneError: " << e.what();
    }
    out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

class ValidatorCorpus : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = corpus_dir("PHOTONMAP_GLTF_VALIDATOR_DIR", "gltf-validator");
        if (!fs::exists(m_dir / "MANIFEST.tsv")) GTEST_SKIP() << "no glTF-Validator corpus at " << m_dir;
        m_rows = read_manifest(m_dir / "MANIFEST.tsv");
        ASSERT_FALSE(m_rows.empty());
    }
    fs::path m_dir;
    std::vector<std::map<std::string, std::string>> m_rows;
};

TEST_F(ValidatorCorpus, EveryAssetWithErrorsIsRefused) {
    int refused = 0, total = 0;
    for (auto& row : m_rows) {
        if (std::stoi(row["expected_errors"]) == 0) continue;
        ++total;
        const fs::path file = m_dir / fs::u8path(row["path"]);
        const Outcome o = load(file);
        if (o.loaded) {
            ADD_FAILURE() << row["path"] << " loaded, but the validator expects " << row["expected_errors"]
                          << " error(s): " << row["expected_error_codes"];
            continue;
        }
        EXPECT_FALSE(o.error.empty()) << row["path"];
        // The message starts with the source it is about.
        EXPECT_EQ(o.error.rfind(file.string(), 0), 0u) << row["path"] << ": " << o.error;
        ++refused;
    }
    RecordProperty("refused", refused);
    std::cout << "[          ] refused " << refused << " / " << total << " assets with validator errors\n";
    EXPECT_EQ(refused, total);
    EXPECT_GT(total, 200);
}

TEST_F(ValidatorCorpus, EveryAssetWithoutErrorsLoads) {
    int loaded = 0, total = 0;
    for (auto& row : m_rows) {
        if (std::stoi(row["expected_errors"]) != 0) continue;
        ++total;
        const Outcome o = load(m_dir / fs::u8path(row["path"]));
        if (o.loaded) ++loaded;
        else
            EXPECT_NE(o.error.find("extension"), std::string::npos)
                << row["path"] << " was refused, but only an unsupported required extension may refuse it: "
                << o.error;
    }
    std::cout << "[          ] loaded " << loaded << " / " << total << " assets without validator errors\n";
    EXPECT_GT(total, 100);
}

// The service loads with allow_external_files = false: no asset may crash
// that way either, and any refusal is a SceneError.
TEST_F(ValidatorCorpus, NoAssetCrashesWithoutExternalFiles) {
    for (auto& row : m_rows) {
        const fs::path file = m_dir / fs::u8path(row["path"]);
        std::ifstream in(file, std::ios::binary);
        const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), {});
        try {
            pm::Scene::load_from_memory(bytes, {.allow_external_files = false, .source_name = row["path"]});
            EXPECT_EQ(std::stoi(row["expected_errors"]), 0) << row["path"];
        } catch (const pm::SceneError& e) {
            EXPECT_NE(std::string(e.what()), "") << row["path"];
        } catch (const std::exception& e) {
            ADD_FAILURE() << row["path"] << ": not a SceneError: " << e.what();
        }
    }
}

class SampleAssets : public ::testing::Test {
protected:
    void SetUp() override {
        m_dir = corpus_dir("PHOTONMAP_GLTF_SAMPLES_DIR", "gltf-sample-assets");
        if (!fs::exists(m_dir / "MANIFEST.tsv")) GTEST_SKIP() << "no glTF sample assets at " << m_dir;
        m_rows = read_manifest(m_dir / "MANIFEST.tsv");
        ASSERT_FALSE(m_rows.empty());
    }
    fs::path m_dir;
    std::vector<std::map<std::string, std::string>> m_rows;
};

TEST_F(SampleAssets, AllLoadWithTheirTriangles) {
    int loaded = 0;
    for (auto& row : m_rows) {
        const Outcome o = load(m_dir / fs::u8path(row["path"]));
        const bool requires_extension = !row["extensionsRequired"].empty() && row["extensionsRequired"] != "-";
        if (!o.loaded) {
            EXPECT_TRUE(requires_extension) << row["path"] << ": " << o.error;
            EXPECT_NE(o.error.find("extension"), std::string::npos) << row["path"] << ": " << o.error;
            continue;
        }
        ++loaded;
        if (std::stol(row["triangles"]) > 0) EXPECT_GT(o.triangles, 0u) << row["path"];
    }
    std::cout << "[          ] loaded " << loaded << " / " << m_rows.size() << " sample assets\n";
}

// The largest model (about a million triangles): loads, and in reasonable time.
TEST_F(SampleAssets, MillionTriangleModelLoads) {
    for (auto& row : m_rows) {
        if (std::stol(row["triangles"]) < 1000000) continue;
        const Outcome o = load(m_dir / fs::u8path(row["path"]));
        ASSERT_TRUE(o.loaded) << row["path"] << ": " << o.error;
        EXPECT_GT(o.triangles, 1000000u);
        EXPECT_LT(o.ms, 30000.0) << row["path"];
        std::cout << "[          ] " << row["path"] << ": " << o.triangles << " triangles in " << o.ms << " ms\n";
    }
}

TEST(SharedScenes, CornellBoxesLoad) {
    const fs::path shared(PHOTONMAP_SHARED_DIR);
    const std::vector<std::pair<fs::path, std::size_t>> scenes = {
        {shared / "external/cornellbox-vinc3r/BJS-2.80-Eevee-gltf/assets/cornellBox-2.80-Eevee-gltf.gltf", 4410},
        {shared / "scenes/cornell-glass/cornell-glass.gltf", 1},
        {shared / "scenes/cornell-empty/cornell-empty.gltf", 12},
        {fs::path(PHOTONMAP_SCENES_DIR) / "cornell-glass/cornell-glass.gltf", 1},
        {fs::path(PHOTONMAP_SCENES_DIR) / "cornell-empty/cornell-empty.gltf", 12},
    };
    int found = 0;
    for (const auto& [file, triangles] : scenes) {
        if (!fs::exists(file)) continue;
        ++found;
        const Outcome o = load(file);
        ASSERT_TRUE(o.loaded) << file << ": " << o.error;
        EXPECT_GE(o.triangles, triangles) << file;
    }
    if (found == 0) GTEST_SKIP() << "no shared scenes found";
}

} // namespace
