// Internal: a JSON value of a scene file with the key path that led to it, so every parser of a
// scene's parts (host/scene/*.cpp) names where a problem is.
#pragma once

#include <cmath>
#include <filesystem>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "volart/error.hpp"

namespace volart::detail {

using nlohmann::json;

// A JSON value with the key path that led to it, so every error names where it is.
class Node {
  public:
    Node(const json& value, std::string path, const std::string& origin)
        : value_(&value), path_(std::move(path)), origin_(&origin) {}

    [[noreturn]] void Fail(const std::string& message) const {
        throw InvalidArgument(*origin_ + ": " + (path_.empty() ? "(top level)" : path_) + ": " +
                              message);
    }
    const json& value() const { return *value_; }
    const std::string& path() const { return path_; }
    const std::string& origin() const { return *origin_; }

    bool Has(const std::string& key) const { return value_->contains(key); }
    Node At(const std::string& key) const {
        if (!Has(key)) Fail("missing key '" + key + "'");
        return Child(key);
    }
    std::optional<Node> Get(const std::string& key) const {
        if (!Has(key)) return std::nullopt;
        return Child(key);
    }
    // Objects only; unknown keys are errors, so a typo never passes silently.
    void Object(std::initializer_list<const char*> allowed) const {
        Object(std::vector<std::string>(allowed.begin(), allowed.end()));
    }
    void Object(const std::vector<std::string>& allowed) const {
        if (!value_->is_object()) Fail("expected an object");
        for (const auto& [key, v] : value_->items()) {
            bool ok = false;
            for (const auto& a : allowed) ok = ok || key == a;
            if (!ok) {
                std::string list;
                for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
                Child(key).Fail("unknown key (expected one of: " + list + ")");
            }
        }
    }
    std::vector<std::pair<std::string, Node>> Items() const {
        if (!value_->is_object()) Fail("expected an object");
        std::vector<std::pair<std::string, Node>> out;
        for (const auto& [key, v] : value_->items()) out.emplace_back(key, Child(key));
        return out;
    }
    std::vector<Node> Array() const {
        if (!value_->is_array()) Fail("expected an array");
        std::vector<Node> out;
        for (std::size_t i = 0; i < value_->size(); ++i)
            out.emplace_back((*value_)[i], path_ + "[" + std::to_string(i) + "]", *origin_);
        return out;
    }
    double Number() const {
        if (!value_->is_number()) Fail("expected a number");
        const double d = value_->get<double>();
        if (!std::isfinite(d)) Fail("expected a finite number");
        return d;
    }
    float Float() const { return float(Number()); }
    float Float(double lo, double hi) const {
        const double d = Number();
        if (d < lo || d > hi) Fail("expected a number in [" + Str(lo) + ", " + Str(hi) + "]");
        return float(d);
    }
    int Int(long lo, long hi) const {
        if (!value_->is_number_integer()) Fail("expected an integer");
        const long v = value_->get<long>();
        if (v < lo || v > hi) Fail("expected an integer in [" + Str(lo) + ", " + Str(hi) + "]");
        return int(v);
    }
    bool Bool() const {
        if (!value_->is_boolean()) Fail("expected true or false");
        return value_->get<bool>();
    }
    std::string String() const {
        if (!value_->is_string()) Fail("expected a string");
        return value_->get<std::string>();
    }
    template <int N>
    glm::vec<N, float> Vec() const {
        if (!value_->is_array() || value_->size() != std::size_t(N)) Fail(NumbersMessage(N));
        glm::vec<N, float> v;
        for (int i = 0; i < N; ++i) {
            const json& e = (*value_)[std::size_t(i)];
            if (!e.is_number() || !std::isfinite(e.get<double>())) Fail(NumbersMessage(N));
            v[i] = e.get<float>();
        }
        return v;
    }
    glm::vec3 Color() const {
        const glm::vec3 c = Vec<3>();
        for (int i = 0; i < 3; ++i)
            if (c[i] < 0.0f) Fail("colour components must be >= 0");
        return c;
    }
    template <class T>
    T Choice(std::initializer_list<std::pair<const char*, T>> options) const {
        const std::string s = String();
        std::string list;
        for (const auto& [name, v] : options) {
            if (s == name) return v;
            list += (list.empty() ? "" : ", ") + std::string(name);
        }
        Fail("unknown value '" + s + "' (expected one of: " + list + ")");
    }

  private:
    Node Child(const std::string& key) const {
        return Node((*value_)[key], path_.empty() ? key : path_ + "." + key, *origin_);
    }
    static std::string NumbersMessage(int n) {
        return "expected " + std::to_string(n) + " numbers";
    }
    template <class T>
    static std::string Str(T v) {
        std::ostringstream s;
        s << v;
        return s.str();
    }

    const json* value_;
    std::string path_;
    const std::string* origin_;
};

// The entry of `kinds` (each with `name` and `keys`) that node n's "type" names, after checking n's
// keys against it ("type" and the entry's keys); fails naming the known types as `what`s.
template <class Kind>
const Kind& TypedEntry(const Node& n, const std::vector<Kind>& kinds, const char* what) {
    const std::string type = n.At("type").String();
    const Kind* kind = nullptr;
    std::string names;
    for (const Kind& k : kinds) {
        if (type == k.name) kind = &k;
        names += (names.empty() ? "" : ", ") + std::string(k.name);
    }
    if (!kind)
        n.At("type").Fail("unknown " + std::string(what) + " '" + type +
                          "' (expected one of: " + names + ")");
    std::vector<std::string> keys = {"type"};
    keys.insert(keys.end(), kind->keys.begin(), kind->keys.end());
    n.Object(keys);
    return *kind;
}

// Parses JSON text. A syntax error, or a number no double holds (1e400), is an InvalidArgument
// naming `origin` and, for the number, the key path where it stands (nlohmann reports neither
// the path nor, for the number, the JSON it broke).
json ParseJson(const std::string& text, const std::string& origin);

// A text file's contents; IoError naming the file and `what` it is if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path, const char* what);

}  // namespace volart::detail
