#pragma once
// Typed errors thrown at the library boundary. Every message names where the
// input was wrong (file, node, mesh, primitive, accessor, JSON path, setting);
// the same facts are fields, so callers need not parse what().
#include <stdexcept>
#include <string>

namespace pm {

// Where bad input was found. Either part may be empty (in-memory input has
// LoadOptions::source_name as its file; a whole-file problem has no element).
struct ErrorLocation {
    std::string file;    // the scene file (or source name) being read
    std::string element; // within it: a JSON path such as "/meshes/3/primitives/0", or "mesh 3 primitive 0"
};

// Base of every error libphotonmap throws on purpose.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
    Error(const std::string& message, ErrorLocation where) : std::runtime_error(message), m_where(std::move(where)) {}
    const ErrorLocation& where() const { return m_where; }

private:
    ErrorLocation m_where;
};

// The scene input (glTF/GLB bytes or file) is malformed, unsupported or unsafe.
// Scene::load and load_from_memory always fill where().file.
class SceneError : public Error {
public:
    using Error::Error;
};

// The scene's images would decode to more than LoadOptions::max_texture_bytes
// (textures with their mip levels, and the environment image); where().element
// names the image ("images[3]", or the environment's element). Thrown before
// the image is decoded.
class TextureBudgetError : public SceneError {
public:
    using SceneError::SceneError;
};

// A setting is out of its documented range or unknown. field() names it (a
// settings field such as "spp", a JSON key, or "" when no one field is at fault).
class SettingsError : public Error {
public:
    explicit SettingsError(const std::string& message) : Error(message) {}
    SettingsError(std::string field, const std::string& message) : Error(message), m_field(std::move(field)) {}
    const std::string& field() const { return m_field; }

private:
    std::string m_field;
};

// Reading or writing an image file failed.
class ImageError : public Error {
public:
    using Error::Error;
};

// Work was cancelled through a CancelToken.
class Cancelled : public Error {
public:
    Cancelled() : Error("cancelled") {}
};

} // namespace pm
