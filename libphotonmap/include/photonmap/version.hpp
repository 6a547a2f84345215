#pragma once
namespace pm {
inline constexpr const char* kVersion = "0.1.0";
}
