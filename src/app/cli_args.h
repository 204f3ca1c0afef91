// A small command-line parser: "--name VALUE", "--name=VALUE", boolean "--flag"s and
// positional arguments. Every option a command does not take is an error naming it.
#pragma once
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace voltex {

class Args {
public:
    // `flags`: options that take no value. Every other "--x" takes one.
    Args(const std::vector<std::string>& argv, const std::set<std::string>& flags);

    std::optional<std::string> value(const std::string& name);  // last one given wins
    std::vector<std::string> values(const std::string& name);   // all, in order
    bool flag(const std::string& name);
    std::vector<std::string> positionals() const { return positionals_; }

    // Throws voltex::Error for any option not asked for by value()/values()/flag().
    void finish() const;

    // Typed getters; errors name the option.
    std::optional<double> number(const std::string& name);
    std::optional<uint32_t> count(const std::string& name, uint32_t min, uint32_t max);

private:
    struct Item {
        std::string name, value;
        bool used = false;
    };
    std::vector<Item> items_;
    std::vector<std::string> positionals_;
};

// "1,2,4" -> {"1","2","4"}
std::vector<std::string> split_list(const std::string& s, char sep = ',');

}  // namespace voltex
