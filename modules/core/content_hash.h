#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace strata {

// FNV-1a over 64-bit words: fast enough to fingerprint a volume or a mesh on a cache miss
// (about a millisecond for a 64^3 float volume), and collisions between two real data sets
// are not a practical concern at 64 bits. Used by the GPU caches to find data again that
// arrives as a new object with the same content (a restyled copy).
class ContentHash {
public:
    void add(const void* data, std::size_t bytes) {
        const auto* p = static_cast<const std::uint8_t*>(data);
        std::size_t i = 0;
        for (; i + 8 <= bytes; i += 8) {
            std::uint64_t word;
            std::memcpy(&word, p + i, 8);
            mix(word);
        }
        std::uint64_t tail = 0;
        if (bytes > i)
            std::memcpy(&tail, p + i, bytes - i);
        mix(tail ^ (static_cast<std::uint64_t>(bytes - i) << 56));
    }
    void add(double v) { add(&v, sizeof(v)); }
    void add(std::uint64_t v) { mix(v); }
    std::uint64_t value() const { return h_; }

private:
    void mix(std::uint64_t word) {
        h_ ^= word;
        h_ *= 0x100000001b3ull;
        h_ ^= h_ >> 29;
    }
    std::uint64_t h_ = 0xcbf29ce484222325ull;
};

}  // namespace strata
