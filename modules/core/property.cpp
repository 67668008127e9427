#include "property.h"

#include <cmath>
#include <filesystem>

#include "network.h"
#include "processor.h"
#include "search_path.h"
#include "strings.h"

namespace strata {

Property::Property(std::string identifier, std::string displayName, std::string help,
                   InvalidationLevel level)
    : identifier_(std::move(identifier)),
      displayName_(std::move(displayName)),
      help_(std::move(help)),
      level_(level) {}

std::string Property::path() const {
    return owner_ ? owner_->identifier() + "." + identifier_ : identifier_;
}

Json Property::describe() const {
    Json j;
    j["identifier"] = identifier_;
    j["name"] = displayName_;
    j["type"] = typeName();
    j["default"] = defaultJson();
    j["invalidates"] = level_ == InvalidationLevel::Output ? "output" : "resources";
    j["help"] = help_;
    return j;
}

int Property::addObserver(Observer observer) {
    observers_.emplace_back(nextObserver_, std::move(observer));
    return nextObserver_++;
}

void Property::removeObserver(int handle) {
    std::erase_if(observers_, [handle](const auto& o) { return o.first == handle; });
}

void Property::changed() {
    if (owner_)
        owner_->invalidate(level_);
    // Copy: an observer (a property link) may add or remove observers while running.
    const auto observers = observers_;
    for (const auto& [handle, observer] : observers)
        observer(*this);
}

namespace {

// The compact JSON of `value`, cut once it passes `limit` bytes: the recursion ends after at
// most `limit` levels however deep the value is, and invalid UTF-8 shows as U+FFFD.
void boundedDump(const Json& value, std::string& out, std::size_t limit) {
    if (out.size() > limit)
        return;
    if (value.is_array() || value.is_object()) {
        out += value.is_array() ? '[' : '{';
        bool first = true;
        for (auto it = value.begin(); it != value.end() && out.size() <= limit; ++it) {
            if (!first)
                out += ',';
            first = false;
            if (value.is_object())
                out += Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace) + ':';
            boundedDump(it.value(), out, limit);
        }
        out += value.is_array() ? ']' : '}';
        return;
    }
    out += value.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace

std::string describeJsonValue(const Json& value) {
    std::string text;
    boundedDump(value, text, 40);
    if (text.size() > 40)
        text = text.substr(0, 37) + "...";
    const char* kind = value.is_string()    ? "string "
                       : value.is_boolean() ? "boolean "
                       : value.is_number()  ? "number "
                       : value.is_array()   ? "array "
                       : value.is_object()  ? "object "
                                            : "";
    return kind + text;
}

std::string jsonText(const Json& value) {
    if (value.is_number_float())
        return formatNumber(value.get<double>());
    if (value.is_array()) {
        std::string out = "[";
        for (std::size_t i = 0; i < value.size(); ++i)
            out += (i ? ", " : "") + jsonText(value[i]);
        return out + "]";
    }
    return value.dump();
}

bool PropertyTraits<bool>::fromJson(const Json& j, const std::string& where) {
    if (!j.is_boolean())
        throw Error(where + ": expected true or false, got " + describeJsonValue(j));
    return j.get<bool>();
}

int PropertyTraits<int>::fromJson(const Json& j, const std::string& where) {
    if (j.is_number_integer()) {
        const auto v = j.get<std::int64_t>();
        if (v >= INT32_MIN && v <= INT32_MAX)
            return static_cast<int>(v);
    }
    if (j.is_number_unsigned() && j.get<std::uint64_t>() <= INT32_MAX) {
        return static_cast<int>(j.get<std::uint64_t>());
    }
    throw Error(where + ": expected an integer, got " + describeJsonValue(j));
}

double PropertyTraits<double>::fromJson(const Json& j, const std::string& where) {
    if (!j.is_number())
        throw Error(where + ": expected a number, got " + describeJsonValue(j));
    const double v = j.get<double>();
    if (!std::isfinite(v))
        throw Error(where + ": expected a finite number, got " + j.dump());
    return v;
}

std::string PropertyTraits<std::string>::fromJson(const Json& j, const std::string& where) {
    if (!j.is_string())
        throw Error(where + ": expected a string, got " + describeJsonValue(j));
    return j.get<std::string>();
}

OptionProperty::OptionProperty(std::string identifier, std::string displayName,
                               std::vector<std::string> options, std::string defaultValue,
                               std::string help, InvalidationLevel level)
    : ValueProperty<std::string>(std::move(identifier), std::move(displayName),
                                 std::move(defaultValue), std::move(help), level),
      options_(std::move(options)) {}

Json OptionProperty::describe() const {
    Json j = ValueProperty<std::string>::describe();
    j["options"] = options_;
    return j;
}

std::size_t OptionProperty::index() const {
    // validate() admits only the options, so the value is always found.
    for (std::size_t i = 0; i < options_.size(); ++i) {
        if (options_[i] == get())
            return i;
    }
    throw std::logic_error(path() + ": the value '" + get() + "' is not an option");
}

void OptionProperty::validate(const std::string& value, const std::string& where) const {
    for (const auto& option : options_) {
        if (option == value)
            return;
    }
    throw Error(where + ": '" + value + "' is not one of " + joinList(options_));
}

FilePathProperty::FilePathProperty(std::string identifier, std::string displayName,
                                   std::string help, std::vector<std::string> extensions)
    : ValueProperty<std::string>(std::move(identifier), std::move(displayName), "",
                                 std::move(help)),
      extensions_(std::move(extensions)) {}

Json FilePathProperty::describe() const {
    Json j = ValueProperty<std::string>::describe();
    j["extensions"] = extensions_;
    return j;
}

std::string FilePathProperty::resolve() const {
    const std::string who = owner() ? owner()->info().identifier : path();
    if (get().empty())
        throw Error(who + ": property '" + identifier() + "' names no file");
    const SearchPath fallback;
    const SearchPath& searchPath =
        owner() && owner()->network() ? owner()->network()->searchPath() : fallback;
    return searchPath.resolve(get(), who).string();
}

}  // namespace strata
