#include <photonmap/error.hpp>
#include <photonmap/image_metrics.hpp>

#include <nlohmann/json.hpp>

#include <fstream>

namespace pm {

std::vector<std::pair<std::string, PixelRect>> read_regions(const std::filesystem::path& file,
                                                            const std::string& scene, int width, int height) {
    std::ifstream in(file);
    if (!in) throw Error(file.string() + ": cannot open");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        throw Error(file.string() + ": invalid JSON: " + e.what());
    }
    if (!j.contains(scene) || !j[scene].is_object()) throw Error(file.string() + ": no regions for '" + scene + "'");
    std::vector<std::pair<std::string, PixelRect>> out;
    for (const auto& [name, r] : j[scene].items()) {
        if (!r.is_array() || r.size() != 4) throw Error(file.string() + ": region " + name + " needs 4 numbers");
        const double sx = width / 512.0, sy = height / 512.0;
        out.push_back({name, PixelRect{int(r[0].get<double>() * sx), int(r[1].get<double>() * sy),
                                       int(r[2].get<double>() * sx), int(r[3].get<double>() * sy)}});
    }
    return out;
}

} // namespace pm
