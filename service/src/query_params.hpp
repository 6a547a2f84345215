#pragma once
// Query strings to typed settings: pure functions of the parameter list and
// the limits, with no HTTP types, so they can be unit-tested and fuzzed alone.
// Every failure is a QueryError naming the parameter; nothing else escapes.
#include "http_types.hpp"
#include "service_limits.hpp"

#include <photonmap/frame.hpp>
#include <photonmap/image_io.hpp>
#include <photonmap/render.hpp>
#include <photonmap/settings.hpp>

#include <glm/vec3.hpp>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

namespace pmd {

class QueryError : public std::runtime_error {
public:
    QueryError(std::string parameter, const std::string& message)
        : std::runtime_error(message), m_parameter(std::move(parameter)) {}
    // The offending query parameter ("" when the query as a whole is wrong).
    const std::string& parameter() const { return m_parameter; }

private:
    std::string m_parameter;
};

// POST /v1/scenes: PhotonSettings field names, and `quality` (a library preset
// whose photon part is the baseline that explicit fields override). Validated
// by the library and against limits.max_photons.
pm::PhotonSettings parse_photon_query(const QueryParams& query, const Limits& limits);
// POST /v1/scenes `name`: a label for people (the client sends the file name),
// at most 200 bytes without control characters; "" when absent.
std::string parse_scene_name(const QueryParams& query);

// The scene's own camera N.
struct SceneCamera {
    std::size_t index = 0;
};
// A camera given by eye and target (up defaults to +Y, yfov to 0.8 rad).
struct LookAtCamera {
    glm::vec3 eye{0.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float yfov = 0.8f;
};
using CameraSpec = std::variant<SceneCamera, LookAtCamera>;

enum class ImageFormat { png, exr };

struct FrameQuery {
    CameraSpec camera = SceneCamera{};
    pm::RenderSettings render;
    pm::Layer layer = pm::Layer::combined;
    ImageFormat format = ImageFormat::png;
    float exposure = 1.0f;      // PNG only
    pm::ToneCurve tone = pm::ToneCurve::clip; // PNG only: tonemap=clip|aces
    bool aux_layers = false;    // EXR only: aux=on adds albedo, normal, Z
    double wait_seconds = 10.0; // how long to wait for a build in progress
    std::optional<pm::PixelRegion> region; // region=x0,y0,x1,y1: only these pixels (a tile)
    double target_error = 0.0;  // target_error=E: add rounds until the frame's estimated RMSE <= E
    double time_budget = 0.0;   // time_budget=S: no round that would end past S seconds
    // Progressive photon mapping (pm::render_progressive): progressive=1
    // streams a refinement per pass; quality=converge (the default preset's
    // settings) answers the last pass's frame alone. Both stop at
    // max_passes, target_error or time_budget (which then bounds the passes,
    // defaults to kDefaultProgressiveSeconds and is cut to
    // --max-progressive-seconds).
    bool progressive = false;
    bool converge = false;
    int max_passes = 0;         // max_passes=N (progressive or converge only)
};

constexpr double kDefaultProgressiveSeconds = 30.0;

// "x0,y0,x1,y1": integers with x0 < x1, y0 < y1, all >= 0 (the frame's size
// is checked once width and height are known).
pm::PixelRegion parse_region(const std::string& parameter, const std::string& text);

// GET .../frame and path frames: camera, RenderSettings field names, `quality`
// (the preset's render part as baseline), layer, format, exposure, wait, region.
// With camera_allowed false (a path frame,
// whose pose comes from the path) any camera parameter is an error.
FrameQuery parse_frame_query(const QueryParams& query, const Limits& limits, bool camera_allowed = true);

// "a=1&b=x%20y" -> pairs in order, percent- and '+'-decoded, repeats kept
// (so that check_unique refuses width=32&width=32 too). Never throws.
QueryParams parse_query_string(std::string_view text);

// "x,y,z" -> vec3 of finite numbers; throws QueryError naming `parameter`.
glm::vec3 parse_vec3(const std::string& parameter, const std::string& text);

} // namespace pmd
