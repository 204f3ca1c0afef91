#include "app/cli_args.h"

#include <cmath>

#include "util/error.h"

namespace voltex {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& flags) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (a.size() > 2 && a.rfind("--", 0) == 0) {
            auto eq = a.find('=');
            std::string name = a.substr(0, eq);
            if (flags.count(name)) {
                if (eq != std::string::npos) throw Error(name + ": takes no value");
                items_.push_back({name, "", false});
            } else if (eq != std::string::npos) {
                items_.push_back({name, a.substr(eq + 1), false});
            } else {
                if (i + 1 >= argv.size()) throw Error(name + ": needs a value");
                items_.push_back({name, argv[++i], false});
            }
        } else if (a == "-o") {
            if (i + 1 >= argv.size()) throw Error("-o: needs a file name");
            items_.push_back({"-o", argv[++i], false});
        } else if (a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.')) {
            throw Error(a + ": unknown option");
        } else {
            positionals_.push_back(a);
        }
    }
}

std::optional<std::string> Args::value(const std::string& name) {
    std::optional<std::string> v;
    for (auto& it : items_)
        if (it.name == name) {
            it.used = true;
            v = it.value;
        }
    return v;
}

std::vector<std::string> Args::values(const std::string& name) {
    std::vector<std::string> v;
    for (auto& it : items_)
        if (it.name == name) {
            it.used = true;
            v.push_back(it.value);
        }
    return v;
}

bool Args::flag(const std::string& name) {
    bool found = false;
    for (auto& it : items_)
        if (it.name == name) found = it.used = true;
    return found;
}

void Args::finish() const {
    for (auto& it : items_)
        if (!it.used) throw Error(it.name + ": unknown option for this command (see voltex --help)");
}

std::optional<double> Args::number(const std::string& name) {
    auto v = value(name);
    if (!v) return std::nullopt;
    std::size_t pos = 0;
    double d;
    try {
        d = std::stod(*v, &pos);
    } catch (...) {
        throw Error(name + ": '" + *v + "' is not a number");
    }
    if (pos != v->size() || !std::isfinite(d)) throw Error(name + ": '" + *v + "' is not a finite number");
    return d;
}

std::optional<uint32_t> Args::count(const std::string& name, uint32_t min, uint32_t max) {
    auto d = number(name);
    if (!d) return std::nullopt;
    if (*d < min || *d > max || std::floor(*d) != *d)
        throw Error(name + ": must be a whole number from " + std::to_string(min) + " to " + std::to_string(max));
    return uint32_t(*d);
}

std::vector<std::string> split_list(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

}  // namespace voltex
