#include "output_paths.hpp"

#include <photonmap/error.hpp>

#include <system_error>
#include <unistd.h>

namespace pm::cli {

namespace fs = std::filesystem;

void check_writable(const std::string& flag, const fs::path& path) {
    std::error_code ec;
    const std::string where = flag + " " + path.string() + ": ";
    if (fs::is_directory(path, ec)) throw SettingsError(where + "is a directory");
    const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    if (!fs::is_directory(dir, ec)) throw SettingsError(where + "directory " + dir.string() + " does not exist");
    // A temporary is created beside the file and renamed over it: the directory must be writable.
    if (access(dir.c_str(), W_OK | X_OK) != 0) throw SettingsError(where + "directory " + dir.string() + " is not writable");
    if (fs::exists(path, ec) && access(path.c_str(), W_OK) != 0) throw SettingsError(where + "exists and is not writable");
}

fs::path PendingOutputs::temporary_for(const fs::path& final_path) {
    fs::path tmp = final_path;
    tmp += ".partial-" + std::to_string(getpid());
    m_files.emplace_back(tmp, final_path);
    return tmp;
}

void PendingOutputs::commit() {
    for (const auto& [tmp, final_path] : m_files) {
        std::error_code ec;
        fs::rename(tmp, final_path, ec);
        if (ec) throw ImageError(final_path.string() + ": " + ec.message());
    }
    m_files.clear();
}

PendingOutputs::~PendingOutputs() {
    for (const auto& [tmp, final_path] : m_files) {
        std::error_code ec;
        fs::remove(tmp, ec);
    }
}

} // namespace pm::cli
