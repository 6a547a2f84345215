#pragma once
// Output files of `photonmap render`: checked before the render starts, then
// written to temporaries renamed into place, so neither an unwritable path
// nor a Ctrl-C leaves a half-written file behind after minutes of rendering.
#include <filesystem>
#include <string>
#include <vector>

namespace pm::cli {

// Throws SettingsError naming the flag when `path` cannot be created or
// replaced (missing or read-only directory, a directory in the way).
void check_writable(const std::string& flag, const std::filesystem::path& path);

class PendingOutputs {
public:
    ~PendingOutputs(); // removes temporaries never committed
    // Where to write `final_path` for now.
    std::filesystem::path temporary_for(const std::filesystem::path& final_path);
    // Renames every temporary into place.
    void commit();

private:
    std::vector<std::pair<std::filesystem::path, std::filesystem::path>> m_files; // temporary, final
};

} // namespace pm::cli
