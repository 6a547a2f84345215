#pragma once
// Typed errors thrown at the library boundary. Every message names where the
// input was wrong (file, node, mesh, primitive, accessor, JSON path, setting).
#include <stdexcept>
#include <string>

namespace pm {

// Base of every error libphotonmap throws on purpose.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The scene input (glTF/GLB bytes or file) is malformed, unsupported or unsafe.
class SceneError : public Error {
public:
    using Error::Error;
};

// A setting is out of its documented range or unknown.
class SettingsError : public Error {
public:
    using Error::Error;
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
