#pragma once
// Shared state of one validation run: the issue report, typed readers for
// JSON members (each problem reported at the member's JSON path) and what
// the passes learn about buffers, buffer views and accessors.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace pm::detail::gltf {

using Json = nlohmann::json;

// ---- Paths and messages ---------------------------------------------------

// "accessors[7].count"; keys that are not identifiers are quoted: attributes["~0x"].
std::string child_path(const std::string& parent, std::string_view key);
std::string child_path(const std::string& parent, std::size_t index);
// Shortest round-tripping text for a number, as a reader expects it ("0.5", "1e+30", "inf").
std::string format_number(double v);
// A JSON value shortened for a message.
std::string describe(const Json& v);

struct Issue {
    std::string path; // empty for the document or container as a whole
    std::string message;
};

// Issues found so far. Only the first few hundred are kept (a broken file
// can have millions); the rest are counted.
class Report {
public:
    void error(const std::string& path, std::string message);
    void warning(const std::string& path, std::string message);
    const std::vector<Issue>& errors() const { return m_errors; }
    const std::vector<Issue>& warnings() const { return m_warnings; }
    bool has_errors() const { return !m_errors.empty(); }
    std::size_t error_count() const { return m_errors.size() + m_dropped_errors; }
    std::size_t dropped_warnings() const { return m_dropped; }

private:
    std::vector<Issue> m_errors;
    std::vector<Issue> m_warnings;
    std::size_t m_dropped_errors = 0;
    std::size_t m_dropped = 0;
};

// ---- What the passes learn ------------------------------------------------

constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123, kUnsignedInt = 5125,
              kFloat = 5126;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

int component_size(int component_type);          // 0 when unknown
int component_count(std::string_view type);      // 0 when unknown
std::string component_type_name(int component_type);

struct BufferInfo {
    bool defined = false;   // the JSON object was well-formed
    std::int64_t byte_length = 0;
    bool has_data = false;  // bytes are available (GLB BIN, data: URI or file)
    std::vector<unsigned char> owned;             // data: URI or file contents
    std::span<const unsigned char> data;          // first byte_length bytes when has_data
    std::string unavailable_reason;               // why there are no bytes
};

enum class ViewUsage { none, vertex, index, other };

struct BufferViewInfo {
    bool defined = false;      // resolvable buffer and sane numbers
    std::int64_t buffer = -1;
    std::int64_t byte_offset = 0;
    std::int64_t byte_length = 0;
    std::int64_t byte_stride = 0;  // 0: not defined
    int target = 0;
    bool fits = false;             // lies inside its buffer
    ViewUsage usage = ViewUsage::none;
    std::string usage_path;        // who set the usage first
    std::vector<std::int64_t> vertex_accessors; // accessors using it as vertex attributes
};

struct SparseInfo {
    std::int64_t count = 0;
    std::int64_t indices_view = -1, indices_offset = 0;
    int indices_type = 0;
    std::int64_t values_view = -1, values_offset = 0;
    bool fits = false; // both views resolved and long enough
};

struct AccessorInfo {
    bool defined = false;        // componentType, type and count are usable
    int component_type = 0;
    int components = 0;          // 1..16
    std::string type;            // "VEC3", ...
    std::int64_t count = 0;
    std::int64_t buffer_view = -1;
    std::int64_t byte_offset = 0;
    bool normalized = false;
    std::vector<double> min, max; // empty when not defined (or malformed)
    bool has_min = false, has_max = false;
    std::optional<SparseInfo> sparse;
    bool fits = false;           // base data lies inside its bufferView (or there is none)
    std::string format() const;  // "{VEC3, FLOAT}"
    std::size_t element_size() const; // bytes, with matrix column padding
    std::size_t last_element_size() const; // without the last column's padding
};

struct PrimitiveInfo {
    std::size_t mesh = 0, index = 0;
    std::string path;             // "meshes[2].primitives[0]"
    int mode = 4;
    std::int64_t position = -1, normal = -1, tangent = -1, indices = -1;
    std::vector<std::int64_t> joints, weights, colors; // by set
    std::int64_t vertex_count = -1; // common attribute count, -1 when unknown
};

// A rule a pass asks the data pass to check on the values of one accessor.
enum class DataRule { indices, unit_vector, tangent, color, animation_input, rotation_output, inverse_bind_matrix };

struct DataCheck {
    DataRule rule;
    std::int64_t accessor = -1;
    std::string path;             // where the accessor is used
    std::int64_t vertex_count = 0; // indices: number of vertices
    bool cubic = false;           // rotation_output: CUBICSPLINE layout
};

// ---- The run --------------------------------------------------------------

enum class Kind {
    root, asset, accessor, animation, animation_channel, animation_target, animation_sampler, buffer, buffer_view,
    camera, image, material, mesh, primitive, node, sampler, scene, skin, texture, texture_info, other
};

struct Context {
    Report report;
    const Json* root = nullptr;
    bool glb = false;
    std::set<std::string, std::less<>> extensions_used;
    std::set<std::string, std::less<>> extensions_required;

    std::vector<BufferInfo> buffers;
    std::vector<BufferViewInfo> views;
    std::vector<AccessorInfo> accessors;
    std::vector<std::string> image_mime; // declared, else recognized, MIME type per image
    std::vector<std::vector<unsigned char>> image_bytes; // encoded data per image (empty when unavailable)
    std::vector<PrimitiveInfo> primitives;
    std::vector<std::int64_t> mesh_targets; // morph targets per mesh, -1 when unknown
    std::vector<char> mesh_skinned;         // some primitive has JOINTS_0
    std::vector<DataCheck> data_checks;
    std::vector<std::int64_t> node_parent;  // -1 for roots
    // (JSON path, texCoord) of every texture binding, per material; filled on first use.
    std::vector<std::optional<std::vector<std::pair<std::string, std::int64_t>>>> material_bindings;

    // Number of elements of a top-level collection ("accessors", ...) or of
    // an extension's ("KHR_lights_punctual.lights", "KHR_materials_variants.variants").
    std::size_t size(std::string_view collection) const;
    // Element i of a top-level collection when it is an object, else nullptr.
    const Json* item(std::string_view collection, std::size_t i) const;
    bool uses(std::string_view extension) const { return extensions_used.count(extension) != 0; }

    // Records how a bufferView is used; a second, different use is an error.
    void use_view(std::int64_t view, ViewUsage usage, const std::string& path);
};

// Numeric range of a member; bounds are inclusive unless marked exclusive.
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_exclusive = false;
    bool hi_exclusive = false;
    bool contains(double v) const;
};
inline Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
inline Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
inline Range unit_interval() { return {0.0, 1.0, false, false}; }
// Byte offsets, lengths and element counts: no file is larger, and sums of
// two of them cannot overflow.
constexpr double kMaxSize = 9007199254740992.0; // 2^53
inline Range size_range(double lo) { return {lo, kMaxSize, false, false}; }

// Typed access to the members of one JSON object. Type errors, missing
// required members and out-of-range values are reported at the member path.
class ObjectReader {
public:
    ObjectReader(Context& ctx, const Json& object, std::string path) : m_ctx(ctx), m_obj(object), m_path(std::move(path)) {}

    const std::string& path() const { return m_path; }
    std::string at(std::string_view key) const { return child_path(m_path, key); }
    const Json* find(std::string_view key) const;
    bool has(std::string_view key) const { return find(key) != nullptr; }
    Context& ctx() const { return m_ctx; }

    // Warns about members outside `known` (extensions and extras are always known).
    void known_members(std::initializer_list<std::string_view> known) const;
    // Checks "extensions" (each one declared, in an expected place) and "extras".
    void extensions(Kind kind) const;

    bool require(std::string_view key) const;
    std::optional<std::int64_t> integer(std::string_view key, bool required, Range range = {}) const;
    std::optional<double> number(std::string_view key, bool required, Range range = {}) const;
    std::optional<std::string> string(std::string_view key, bool required) const;
    std::optional<bool> boolean(std::string_view key) const;
    // An index into `collection`: invalid or unresolved references are errors.
    std::optional<std::int64_t> index(std::string_view key, std::string_view collection, bool required) const;
    const Json* object(std::string_view key, bool required) const;
    // An array with at least `min_items` elements (EMPTY_ENTITY otherwise).
    const Json* array(std::string_view key, bool required, std::size_t min_items = 1) const;
    // An array of numbers of one of the given lengths, each element in range.
    std::optional<std::vector<double>> numbers(std::string_view key, bool required,
                                               std::initializer_list<std::size_t> lengths, Range range = {}) const;
    // An array of unique indices into `collection` (unresolved ones are left
    // out); `positions` receives where each kept one is in the array.
    std::optional<std::vector<std::int64_t>> indices(std::string_view key, std::string_view collection, bool required,
                                                     std::vector<std::size_t>* positions = nullptr) const;
    // A string that should be one of `values` (a warning otherwise, as in the validator).
    std::optional<std::string> enumeration(std::string_view key, bool required,
                                           std::initializer_list<std::string_view> values) const;
    // An integer that must be one of `values`; `strict` makes others an error.
    std::optional<std::int64_t> int_enumeration(std::string_view key, bool required,
                                                std::initializer_list<std::int64_t> values, bool strict) const;
    // Checks a textureInfo member (index, texCoord, KHR_texture_transform).
    void texture_info(std::string_view key, std::initializer_list<std::string_view> extra_members = {}) const;

private:
    Context& m_ctx;
    const Json& m_obj;
    std::string m_path;
};

// True for a JSON number holding an integer value (1 and 1.0 both count).
bool is_integer(const Json& v);
std::int64_t as_integer(const Json& v);

// ---- Passes (one per file) --------------------------------------------------

void check_root(Context& ctx);                // asset, extensionsUsed/Required, collection shapes
void check_buffers(Context& ctx, std::span<const unsigned char> glb_bin, bool has_glb_bin,
                   const struct ResourceAccess& access);
void check_buffer_views(Context& ctx);
void check_accessors(Context& ctx);
void check_images(Context& ctx, const struct ResourceAccess& access);
void check_materials_and_textures(Context& ctx);
void check_meshes(Context& ctx);
void check_nodes_and_scenes(Context& ctx);
void check_skins(Context& ctx);
void check_animations(Context& ctx);
void check_cameras(Context& ctx);
void check_root_extensions(Context& ctx);     // KHR_lights_punctual, KHR_materials_variants
void check_accessor_data(Context& ctx);       // values against min/max, usage rules

} // namespace pm::detail::gltf
