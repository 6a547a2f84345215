#pragma once
// Bearer tokens and the tenants they name: `photonmapd --auth-tokens FILE`,
// one "TOKEN TENANT" per line ('#' comments and blank lines skipped). Tokens
// are kept as SHA-256 digests and compared by digest, so neither the table
// nor a lookup's timing reveals a token's prefix.
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

namespace pmd {

class AuthTokens {
public:
    // Throws std::runtime_error naming the file and line of what is wrong.
    static AuthTokens load(const std::filesystem::path& file);

    std::optional<std::string> tenant(const std::string& token) const;
    std::size_t size() const { return m_tenants.size(); }

private:
    std::map<std::string, std::string> m_tenants; // sha256(token) -> tenant
};

// Tenant names: 1-64 of [A-Za-z0-9_.-].
bool is_valid_tenant(const std::string& name);

} // namespace pmd
