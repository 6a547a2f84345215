#include "auth_tokens.hpp"
#include "content_hash.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

namespace pmd {

bool is_valid_tenant(const std::string& name) {
    return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](unsigned char c) {
        return std::isalnum(c) || c == '_' || c == '.' || c == '-';
    });
}

AuthTokens AuthTokens::load(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("--auth-tokens " + file.string() + ": cannot be read");
    AuthTokens t;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        const std::string where = "--auth-tokens " + file.string() + " line " + std::to_string(n);
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream fields(line);
        std::string token, tenant, extra;
        if (!(fields >> token)) continue; // blank
        if (!(fields >> tenant) || (fields >> extra))
            throw std::runtime_error(where + ": expected \"TOKEN TENANT\"");
        if (token.size() < 16) throw std::runtime_error(where + ": the token is shorter than 16 characters");
        if (!is_valid_tenant(tenant))
            throw std::runtime_error(where + ": tenant '" + tenant + "' is not 1-64 of [A-Za-z0-9_.-]");
        if (!t.m_tenants.emplace(sha256_hex(token), tenant).second)
            throw std::runtime_error(where + ": the token is listed twice");
    }
    if (t.m_tenants.empty()) throw std::runtime_error("--auth-tokens " + file.string() + ": no tokens");
    return t;
}

std::optional<std::string> AuthTokens::tenant(const std::string& token) const {
    const auto it = m_tenants.find(sha256_hex(token));
    if (it == m_tenants.end()) return std::nullopt;
    return it->second;
}

} // namespace pmd
