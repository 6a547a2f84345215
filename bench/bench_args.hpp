#pragma once
// The benchmarks' command lines: `--flag value` pairs and bare switches,
// read in order. A flag missing its value, or a value that is not a
// number where one is wanted, is a pm::SettingsError naming the flag.
#include <photonmap/error.hpp>

#include <exception>
#include <string>

namespace pm::bench {

class ArgList {
public:
    ArgList(int argc, char** argv) : m_argc(argc), m_argv(argv) {}

    // Moves to the next flag; false past the last.
    bool next() {
        if (++m_i >= m_argc) return false;
        m_flag = m_argv[m_i];
        return true;
    }
    const std::string& flag() const { return m_flag; }
    bool is(const char* name) const { return m_flag == name; }

    // The current flag's value (the next argument).
    std::string value() {
        if (m_i + 1 >= m_argc) throw SettingsError(m_flag + ": needs a value");
        return m_argv[++m_i];
    }
    int int_value() {
        return parsed<int>([](const std::string& v, std::size_t* end) { return std::stoi(v, end); });
    }
    double double_value() {
        return parsed<double>([](const std::string& v, std::size_t* end) { return std::stod(v, end); });
    }

    [[noreturn]] void unknown() const { throw SettingsError("unknown option " + m_flag); }

private:
    template <class T, class Parse>
    T parsed(Parse parse) {
        const std::string v = value();
        std::size_t end = 0;
        T n{};
        try {
            n = parse(v, &end);
        } catch (const std::exception&) {
            end = 0;
        }
        if (end == 0 || end != v.size()) throw SettingsError(m_flag + ": '" + v + "' is not a number");
        return n;
    }

    int m_argc;
    char** m_argv;
    int m_i = 0;
    std::string m_flag;
};

} // namespace pm::bench
