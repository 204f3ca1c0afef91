#include "app/regress_suite.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "classify/transfer_function.h"
#include "util/error.h"

namespace fs = std::filesystem;

namespace voltex {
namespace {

using json = nlohmann::json;

// How a case's "options" entry becomes a command-line option: reusing the shared scene
// options means a suite accepts exactly what `voltex render` does, checked the same way.
enum class Kind { Number, String, Flag, Triple, TfName };
struct OptionField {
    const char* key;
    const char* option;
    Kind kind;
};
constexpr OptionField kOptionFields[] = {
    {"width", "--width", Kind::Number},          {"height", "--height", Kind::Number},
    {"spacing", "--spacing", Kind::Number},      {"encoding", "--encoding", Kind::String},
    {"quality", "--quality", Kind::String},      {"framebuffer", "--framebuffer", Kind::String},
    {"tf", "--tf", Kind::TfName},                {"background", "--background", Kind::Triple},
    {"azimuth", "--azimuth", Kind::Number},      {"elevation", "--elevation", Kind::Number},
    {"zoom", "--zoom", Kind::Number},            {"fov", "--fov", Kind::Number},
    {"orthographic", "--orthographic", Kind::Flag}, {"brick_size", "--brick-size", Kind::Number},
    {"division", "--division", Kind::Triple},
};

struct Reader {
    const std::string& path;
    std::string base;  // the suite's folder

    Error fail(const std::string& field, const std::string& what) const {
        return file_error(path, field + ": " + what);
    }
    void only_keys(const json& j, const std::string& where, std::initializer_list<const char*> keys) const {
        if (!j.is_object()) throw fail(where, "must be an object");
        // Not a structured binding: clang 14 (the sanitizer build) cannot capture one.
        for (const auto& item : j.items()) {
            const std::string k = item.key();
            if (std::none_of(keys.begin(), keys.end(), [&](const char* key) { return k == key; }))
                throw fail(where.empty() ? k : where + "." + k, "unknown field");
        }
    }
    std::string string(const json& j, const std::string& field) const {
        if (!j.is_string() || j.get<std::string>().empty()) throw fail(field, "must be a non-empty string");
        return j.get<std::string>();
    }
    double number(const json& j, const std::string& field) const {
        if (!j.is_number()) throw fail(field, "must be a number");
        return j.get<double>();
    }
    std::string file(const json& j, const std::string& field) const {
        fs::path p = string(j, field);
        return p.is_absolute() || base.empty() ? p.string() : (fs::path(base) / p).lexically_normal().string();
    }

    ImageTolerance tolerance(const json& j, const std::string& where, ImageTolerance t) const {
        only_keys(j, where, {"max_diff", "max_fraction", "psnr"});
        if (j.contains("max_diff")) t.max_diff = number(j["max_diff"], where + ".max_diff");
        if (j.contains("max_fraction")) t.max_fraction = number(j["max_fraction"], where + ".max_fraction");
        if (j.contains("psnr")) {
            if (j["psnr"].is_null()) t.min_psnr.reset();  // a case can drop a default PSNR bound
            else t.min_psnr = number(j["psnr"], where + ".psnr");
        }
        check_tolerance(t, path + ": " + where + ".", '_');
        return t;
    }

    std::vector<std::string> options(const json& j, const std::string& where) const {
        if (!j.is_object()) throw fail(where, "must be an object");
        std::vector<std::string> out;
        for (const auto& item : j.items()) {
            const std::string k = item.key();
            const json& v = item.value();
            const std::string field = where + "." + k;
            auto it = std::find_if(std::begin(kOptionFields), std::end(kOptionFields),
                                   [&](const OptionField& f) { return k == f.key; });
            if (it == std::end(kOptionFields)) throw fail(field, "unknown field");
            switch (it->kind) {
            case Kind::Number:
                number(v, field);
                out.insert(out.end(), {it->option, v.dump()});
                break;
            case Kind::String:
                out.insert(out.end(), {it->option, string(v, field)});
                break;
            case Kind::TfName: {
                // A preset name as it is; a TF file, like the scene, relative to the suite.
                auto presets = preset_names();
                std::string tf = string(v, field);
                if (std::find(presets.begin(), presets.end(), tf) == presets.end()) tf = file(v, field);
                out.insert(out.end(), {it->option, tf});
                break;
            }
            case Kind::Flag:
                if (!v.is_boolean()) throw fail(field, "must be true or false");
                if (v.get<bool>()) out.push_back(it->option);
                break;
            case Kind::Triple: {
                if (!v.is_array() || v.size() != 3) throw fail(field, "must be an array of 3 numbers");
                std::string text;
                for (const json& n : v) {
                    number(n, field);
                    if (!text.empty()) text += ',';
                    text += n.dump();
                }
                out.insert(out.end(), {it->option, text});
                break;
            }
            }
        }
        return out;
    }
};

}  // namespace

Suite parse_suite(const std::string& text, const std::string& path) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {
        throw file_error(path, std::string("not valid JSON: ") + e.what());
    }
    Reader r{path, fs::path(path).parent_path().string()};
    r.only_keys(j, "", {"name", "description", "defaults", "cases"});
    Suite suite;
    suite.path = path;
    suite.name = j.contains("name") ? r.string(j["name"], "name") : fs::path(path).stem().string();
    ImageTolerance defaults;
    if (j.contains("defaults")) defaults = r.tolerance(j["defaults"], "defaults", defaults);
    if (!j.contains("cases") || !j["cases"].is_array() || j["cases"].empty())
        throw r.fail("cases", "must be a non-empty array");
    std::set<std::string> names;
    for (std::size_t i = 0; i < j["cases"].size(); ++i) {
        const json& c = j["cases"][i];
        const std::string where = "cases[" + std::to_string(i) + "]";
        r.only_keys(c, where, {"name", "description", "scene", "golden", "tolerance", "options"});
        for (const char* required : {"name", "scene", "golden"})
            if (!c.contains(required)) throw r.fail(where + "." + required, "missing");
        SuiteCase sc;
        sc.name = r.string(c["name"], where + ".name");
        if (!names.insert(sc.name).second) throw r.fail(where + ".name", "'" + sc.name + "' is used twice");
        sc.scene = r.file(c["scene"], where + ".scene");
        sc.golden = r.file(c["golden"], where + ".golden");
        sc.tolerance = c.contains("tolerance") ? r.tolerance(c["tolerance"], where + ".tolerance", defaults) : defaults;
        if (c.contains("options")) sc.options = r.options(c["options"], where + ".options");
        suite.cases.push_back(std::move(sc));
    }
    return suite;
}

Suite load_suite(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw file_error(path, "cannot open suite file");
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_suite(ss.str(), path);
}

const SuiteCase& find_case(const Suite& suite, const std::string& name) {
    for (const auto& c : suite.cases)
        if (c.name == name) return c;
    throw file_error(suite.path, "no case named '" + name + "'");
}

}  // namespace voltex
