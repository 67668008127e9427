#pragma once

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <utility>
#include <vector>

namespace strata {

// A std::vector whose copies share their elements until one of them is changed (copy on
// write). Volume voxels and Mesh arrays are held in these, so that a processor that passes its
// input on with another style (VolumeAppearance, MeshAppearance) or another place in the world
// costs no second copy of the data: on the 640^3 ball those copies were a quarter of the peak.
//
// Reading goes through the const members and never copies. Every non-const member first makes
// the elements this object's own (one copy, when they are shared), so a write never shows in
// another copy. The one thing that can: a pointer, reference or iterator taken from a non-const
// member, written through after this object was copied. Take such pointers after the copies are
// made (as every processor does: it fills a new object and publishes it).
//
// Hand-rolled: the standard library has no copy-on-write container, and a shared_ptr to a const
// vector at every use would spread its handling over each reader and writer of the data.
template <class T>
class SharedVector {
public:
    using value_type = T;
    using size_type = std::size_t;
    using difference_type = std::ptrdiff_t;
    using reference = T&;
    using const_reference = const T&;
    using pointer = T*;
    using const_pointer = const T*;
    using iterator = T*;
    using const_iterator = const T*;

    SharedVector() = default;
    SharedVector(std::vector<T> elements)  // NOLINT(google-explicit-constructor): a vector is one
        : elements_(elements.empty() && elements.capacity() == 0
                        ? nullptr
                        : std::make_shared<std::vector<T>>(std::move(elements))) {}
    SharedVector(std::initializer_list<T> elements) : SharedVector(std::vector<T>(elements)) {}
    explicit SharedVector(size_type count, const T& value = T())
        : SharedVector(std::vector<T>(count, value)) {}
    template <class It>
    SharedVector(It first, It last) : SharedVector(std::vector<T>(first, last)) {}

    // Reading.
    size_type size() const { return elements_ ? elements_->size() : 0; }
    bool empty() const { return size() == 0; }
    size_type capacity() const { return elements_ ? elements_->capacity() : 0; }
    const T* data() const { return elements_ ? elements_->data() : nullptr; }
    const T& operator[](size_type i) const { return (*elements_)[i]; }
    const T& front() const { return elements_->front(); }
    const T& back() const { return elements_->back(); }
    const_iterator begin() const { return data(); }
    const_iterator end() const { return data() + size(); }
    const_iterator cbegin() const { return begin(); }
    const_iterator cend() const { return end(); }
    // The elements as a vector, for code that takes one (no copy).
    const std::vector<T>& vector() const { return elements_ ? *elements_ : empty_(); }
    operator const std::vector<T>&() const { return vector(); }  // NOLINT: reading is free
    // Whether this object shares its elements with another (for the tests).
    bool sharesWith(const SharedVector& other) const {
        return elements_ && elements_ == other.elements_;
    }

    // Writing: each makes the elements this object's own first.
    std::vector<T>& mutableVector() { return own(); }
    T* data() { return empty() ? nullptr : own().data(); }
    T& operator[](size_type i) { return own()[i]; }
    T& front() { return own().front(); }
    T& back() { return own().back(); }
    iterator begin() { return data(); }
    iterator end() { return data() + size(); }
    void push_back(const T& value) { own().push_back(value); }
    void push_back(T&& value) { own().push_back(std::move(value)); }
    template <class... Args>
    T& emplace_back(Args&&... args) {
        return own().emplace_back(std::forward<Args>(args)...);
    }
    void pop_back() { own().pop_back(); }
    void reserve(size_type count) { own().reserve(count); }
    void resize(size_type count) { own().resize(count); }
    void resize(size_type count, const T& value) { own().resize(count, value); }
    void assign(size_type count, const T& value) { own().assign(count, value); }
    template <class It>
    void assign(It first, It last) {
        own().assign(first, last);
    }
    // `at`, `first` and `last` may come from the const members (the shared elements): their
    // places are taken before the elements become this object's own.
    template <class It>
    iterator insert(const_iterator at, It first, It last) {
        const auto offset = at - cbegin();
        auto& v = own();
        v.insert(v.begin() + offset, first, last);
        return v.data() + offset;
    }
    iterator erase(const_iterator first, const_iterator last) {
        const auto from = first - cbegin(), to = last - cbegin();
        auto& v = own();
        v.erase(v.begin() + from, v.begin() + to);
        return v.data() + from;
    }
    // Forgets the elements (another copy keeps its own).
    void clear() { elements_.reset(); }
    void shrink_to_fit() {
        if (elements_ && elements_.use_count() == 1)
            elements_->shrink_to_fit();
    }

    friend bool operator==(const SharedVector& a, const SharedVector& b) {
        return a.elements_ == b.elements_ || std::equal(a.begin(), a.end(), b.begin(), b.end());
    }
    friend bool operator==(const SharedVector& a, const std::vector<T>& b) {
        return std::equal(a.begin(), a.end(), b.begin(), b.end());
    }

private:
    static const std::vector<T>& empty_() {
        static const std::vector<T> none;
        return none;
    }
    std::vector<T>& own() {
        if (!elements_)
            elements_ = std::make_shared<std::vector<T>>();
        else if (elements_.use_count() > 1)
            elements_ = std::make_shared<std::vector<T>>(*elements_);
        return *elements_;
    }

    std::shared_ptr<std::vector<T>> elements_;  // null: no elements
};

}  // namespace strata
