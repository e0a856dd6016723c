#pragma once
// Version of the C++ engine, reported by vibrobed._engine.version().
namespace vibrobed {
inline constexpr const char* kEngineVersion = "0.1.0";
const char* engine_version();
}  // namespace vibrobed
