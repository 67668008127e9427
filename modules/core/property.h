#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "error.h"
#include "json_format.h"

namespace strata {

class Processor;

// What a property change costs: Output re-runs process(); Resources also rebuilds shaders or
// other resources first (initializeResources()).
enum class InvalidationLevel { Output, Resources };

// A named, typed, serializable parameter of a processor. The value lives in the typed subclass;
// this base gives the engine and the workspace format a uniform view: JSON in and out, default
// tracking, help for `strata info`, and change notification (which invalidates the owner and
// drives property links).
class Property {
public:
    using Observer = std::function<void(const Property&)>;

    Property(std::string identifier, std::string displayName, std::string help,
             InvalidationLevel level);
    virtual ~Property() = default;
    Property(const Property&) = delete;
    Property& operator=(const Property&) = delete;

    const std::string& identifier() const { return identifier_; }
    const std::string& displayName() const { return displayName_; }
    const std::string& help() const { return help_; }
    InvalidationLevel invalidationLevel() const { return level_; }
    Processor* owner() const { return owner_; }
    void setOwner(Processor* owner) { owner_ = owner; }
    // "processor.property", for messages.
    std::string path() const;

    virtual std::string typeName() const = 0;
    virtual Json toJson() const = 0;
    virtual Json defaultJson() const = 0;
    // Sets the value from JSON. `where` names the value for error messages (a JSON path or
    // "proc.prop"); a wrong type or an out-of-range value throws Error starting with it.
    virtual void setJson(const Json& value, const std::string& where) = 0;
    virtual bool isDefault() const = 0;
    virtual void resetToDefault() = 0;
    // Type, default, range or options and help, for `strata info --json` and the reference docs.
    virtual Json describe() const;

    int addObserver(Observer observer);
    void removeObserver(int handle);

protected:
    // Called by subclasses after the value changed.
    void changed();

private:
    std::string identifier_;
    std::string displayName_;
    std::string help_;
    InvalidationLevel level_;
    Processor* owner_ = nullptr;
    std::vector<std::pair<int, Observer>> observers_;
    int nextObserver_ = 0;
};

// JSON conversion of property value types. Specialised for each value type; fromJson throws
// Error("<where>: expected ..., got ...").
template <typename T>
struct PropertyTraits;

std::string describeJsonValue(const Json& value);  // short "got ..." text for messages
// Numbers and arrays of numbers as people write them: "1.5", "[1, 0, 0.25]".
std::string jsonText(const Json& value);

template <>
struct PropertyTraits<bool> {
    static std::string typeName() { return "bool"; }
    static Json toJson(bool v) { return v; }
    static bool fromJson(const Json& j, const std::string& where);
};
template <>
struct PropertyTraits<int> {
    static std::string typeName() { return "int"; }
    static Json toJson(int v) { return v; }
    static int fromJson(const Json& j, const std::string& where);
};
template <>
struct PropertyTraits<double> {
    static std::string typeName() { return "float"; }
    static Json toJson(double v) { return v; }
    static double fromJson(const Json& j, const std::string& where);
};
template <>
struct PropertyTraits<std::string> {
    static std::string typeName() { return "string"; }
    static Json toJson(const std::string& v) { return v; }
    static std::string fromJson(const Json& j, const std::string& where);
};
template <int N, typename S>
struct PropertyTraits<glm::vec<N, S, glm::defaultp>> {
    using Vec = glm::vec<N, S, glm::defaultp>;
    static std::string typeName() {
        return std::string(std::is_integral_v<S> ? "ivec" : "vec") + std::to_string(N);
    }
    static Json toJson(const Vec& v) {
        Json j = Json::array();
        for (int i = 0; i < N; ++i)
            j.push_back(v[i]);
        return j;
    }
    static Vec fromJson(const Json& j, const std::string& where) {
        if (!j.is_array() || j.size() != static_cast<std::size_t>(N)) {
            throw Error(where + ": expected an array of " + std::to_string(N) +
                        (std::is_integral_v<S> ? " integers" : " numbers") + ", got " +
                        describeJsonValue(j));
        }
        Vec v;
        for (int i = 0; i < N; ++i) {
            const std::string at = where + "[" + std::to_string(i) + "]";
            if constexpr (std::is_integral_v<S>) {
                v[i] = PropertyTraits<int>::fromJson(j[static_cast<std::size_t>(i)], at);
            } else {
                v[i] = static_cast<S>(
                    PropertyTraits<double>::fromJson(j[static_cast<std::size_t>(i)], at));
            }
        }
        return v;
    }
};

// A list of numbers, e.g. several iso values: JSON [0.5, 1, 2]. Each element must be a finite
// number; messages name the element ("p.isoValues[1]: expected a number, got ...").
template <>
struct PropertyTraits<std::vector<double>> {
    static std::string typeName() { return "floatList"; }
    static Json toJson(const std::vector<double>& v) {
        Json j = Json::array();
        for (double x : v)
            j.push_back(x);
        return j;
    }
    static std::vector<double> fromJson(const Json& j, const std::string& where) {
        if (!j.is_array()) {
            throw Error(where + ": expected an array of numbers, got " + describeJsonValue(j));
        }
        std::vector<double> v;
        v.reserve(j.size());
        for (std::size_t i = 0; i < j.size(); ++i) {
            v.push_back(
                PropertyTraits<double>::fromJson(j[i], where + "[" + std::to_string(i) + "]"));
        }
        return v;
    }
};

// A property holding a value of type T with a default.
template <typename T>
class ValueProperty : public Property {
public:
    ValueProperty(std::string identifier, std::string displayName, T defaultValue,
                  std::string help = "", InvalidationLevel level = InvalidationLevel::Output)
        : Property(std::move(identifier), std::move(displayName), std::move(help), level),
          value_(defaultValue),
          default_(std::move(defaultValue)) {}

    const T& get() const { return value_; }
    const T& defaultValue() const { return default_; }
    // Throws Error if the value is not allowed (out of range, unknown option).
    void set(const T& value) {
        validate(value, path());
        if (value == value_)
            return;
        value_ = value;
        changed();
    }

    std::string typeName() const override { return PropertyTraits<T>::typeName(); }
    Json toJson() const override { return PropertyTraits<T>::toJson(value_); }
    Json defaultJson() const override { return PropertyTraits<T>::toJson(default_); }
    void setJson(const Json& json, const std::string& where) override {
        T value = PropertyTraits<T>::fromJson(json, where);
        validate(value, where);
        if (value == value_)
            return;
        value_ = std::move(value);
        changed();
    }
    bool isDefault() const override { return value_ == default_; }
    void resetToDefault() override {
        if (isDefault())
            return;
        value_ = default_;
        changed();
    }

protected:
    virtual void validate(const T& /*value*/, const std::string& /*where*/) const {}

private:
    T value_;
    T default_;
};

// A numeric property (scalar or vector) with an inclusive range, checked per component.
template <typename T>
class RangedProperty : public ValueProperty<T> {
public:
    RangedProperty(std::string identifier, std::string displayName, T defaultValue, T minValue,
                   T maxValue, std::string help = "",
                   InvalidationLevel level = InvalidationLevel::Output)
        : ValueProperty<T>(std::move(identifier), std::move(displayName), defaultValue,
                           std::move(help), level),
          min_(minValue),
          max_(maxValue) {}

    const T& minValue() const { return min_; }
    const T& maxValue() const { return max_; }

    Json describe() const override {
        Json j = ValueProperty<T>::describe();
        j["min"] = PropertyTraits<T>::toJson(min_);
        j["max"] = PropertyTraits<T>::toJson(max_);
        return j;
    }

protected:
    void validate(const T& value, const std::string& where) const override {
        if constexpr (std::is_arithmetic_v<T>) {
            if (!(value >= min_ && value <= max_))
                outOfRange(value, where);
        } else {
            for (int i = 0; i < T::length(); ++i) {
                if (!(value[i] >= min_[i] && value[i] <= max_[i]))
                    outOfRange(value, where);
            }
        }
    }

private:
    [[noreturn]] void outOfRange(const T& value, const std::string& where) const {
        std::string range;
        if constexpr (std::is_arithmetic_v<T>) {
            range = "[" + jsonText(PropertyTraits<T>::toJson(min_)) + ", " +
                    jsonText(PropertyTraits<T>::toJson(max_)) + "]";
        } else if (min_ == T(min_[0]) && max_ == T(max_[0])) {
            range = "[" + jsonText(Json(min_[0])) + ", " + jsonText(Json(max_[0])) +
                    "] for each component";
        } else {
            range = "from " + jsonText(PropertyTraits<T>::toJson(min_)) + " to " +
                    jsonText(PropertyTraits<T>::toJson(max_));
        }
        throw Error(where + ": " + jsonText(PropertyTraits<T>::toJson(value)) +
                    " is out of range " + range);
    }

    T min_;
    T max_;
};

using BoolProperty = ValueProperty<bool>;
using StringProperty = ValueProperty<std::string>;
using IntProperty = RangedProperty<int>;
using FloatProperty = RangedProperty<double>;
using IntVec2Property = RangedProperty<glm::ivec2>;
using IntVec3Property = RangedProperty<glm::ivec3>;
using FloatVec2Property = RangedProperty<glm::dvec2>;
using FloatVec3Property = RangedProperty<glm::dvec3>;
using FloatVec4Property = RangedProperty<glm::dvec4>;
using FloatListProperty = ValueProperty<std::vector<double>>;

// A colour: RGB components in [0, 1].
class ColorProperty : public FloatVec3Property {
public:
    ColorProperty(std::string identifier, std::string displayName, glm::dvec3 defaultValue,
                  std::string help = "")
        : FloatVec3Property(std::move(identifier), std::move(displayName), defaultValue,
                            glm::dvec3(0.0), glm::dvec3(1.0), std::move(help)) {}
};

// A colour with opacity: RGBA components in [0, 1].
class ColorAlphaProperty : public FloatVec4Property {
public:
    ColorAlphaProperty(std::string identifier, std::string displayName, glm::dvec4 defaultValue,
                       std::string help = "")
        : FloatVec4Property(std::move(identifier), std::move(displayName), defaultValue,
                            glm::dvec4(0.0), glm::dvec4(1.0), std::move(help)) {}
};

// One of a fixed set of named choices, stored by name.
class OptionProperty : public ValueProperty<std::string> {
public:
    OptionProperty(std::string identifier, std::string displayName,
                   std::vector<std::string> options, std::string defaultValue,
                   std::string help = "", InvalidationLevel level = InvalidationLevel::Output);

    const std::vector<std::string>& options() const { return options_; }
    // The current value's position in options().
    std::size_t index() const;
    std::string typeName() const override { return "option"; }
    Json describe() const override;

protected:
    void validate(const std::string& value, const std::string& where) const override;

private:
    std::vector<std::string> options_;
};

// An option whose choices stand for the values of an enum: saved, set and shown by name as any
// OptionProperty (workspaces, --set, the editor and Python see no difference), read by the code
// as the enum, so a processor compares no strings and a misspelt choice is a compile error.
//     EnumProperty<LicKernel> kernel_{"kernel", "Kernel",
//                                     {{LicKernel::Box, "box"}, {LicKernel::Hann, "hann"}},
//                                     LicKernel::Box, "help"};
template <typename E>
class EnumProperty : public OptionProperty {
public:
    struct Choice {
        E value;
        std::string name;
    };
    EnumProperty(std::string identifier, std::string displayName,
                 const std::vector<Choice>& choices, E defaultValue, std::string help = "",
                 InvalidationLevel level = InvalidationLevel::Output)
        : OptionProperty(std::move(identifier), std::move(displayName), namesOf(choices),
                         nameOf(choices, defaultValue), std::move(help), level) {
        for (const Choice& c : choices)
            values_.push_back(c.value);
    }

    E value() const { return values_[index()]; }
    void setValue(E value) {
        for (std::size_t i = 0; i < values_.size(); ++i) {
            if (values_[i] == value) {
                set(options()[i]);
                return;
            }
        }
        throw std::logic_error(path() + ": the enum value has no choice");
    }
    // The name `value` has among `choices` (a value without one is a programming error).
    static std::string nameOf(const std::vector<Choice>& choices, E value) {
        for (const Choice& c : choices) {
            if (c.value == value)
                return c.name;
        }
        throw std::logic_error("EnumProperty: the value has no choice");
    }

private:
    static std::vector<std::string> namesOf(const std::vector<Choice>& choices) {
        std::vector<std::string> names;
        for (const Choice& c : choices)
            names.push_back(c.name);
        return names;
    }

    std::vector<E> values_;
};

// A file name as the user wrote it (relative paths are kept as written, so saved workspaces
// stay portable); resolve() finds the file on the owner's data search path.
class FilePathProperty : public ValueProperty<std::string> {
public:
    FilePathProperty(std::string identifier, std::string displayName, std::string help = "",
                     std::vector<std::string> extensions = {});

    std::string typeName() const override { return "file"; }
    Json describe() const override;
    const std::vector<std::string>& extensions() const { return extensions_; }
    // The existing file this names; throws Error naming the property, the file and where it
    // was searched.
    std::string resolve() const;

private:
    std::vector<std::string> extensions_;
};

}  // namespace strata
