#include "db/blob.hpp"

#include <bit>
#include <cstring>
#include <stdexcept>

namespace vsl::db {

namespace {
std::uint64_t to_little_endian(std::uint64_t v) {
    if constexpr (std::endian::native == std::endian::little) {
        return v;
    } else {
        std::uint64_t r = 0;
        for (int i = 0; i < 8; ++i) r |= ((v >> (8 * i)) & 0xffu) << (8 * (7 - i));
        return r;
    }
}
} // namespace

void encode_f64(std::span<const double> values, Blob& out) {
    const std::size_t start = out.size();
    out.resize(start + values.size() * 8);
    if constexpr (std::endian::native == std::endian::little) {
        if (!values.empty()) std::memcpy(out.data() + start, values.data(), values.size() * 8);
    } else {
        for (std::size_t i = 0; i < values.size(); ++i) {
            const std::uint64_t bits = to_little_endian(std::bit_cast<std::uint64_t>(values[i]));
            std::memcpy(out.data() + start + 8 * i, &bits, 8);
        }
    }
}

std::size_t f64_count(std::span<const std::uint8_t> bytes) {
    if (bytes.size() % 8 != 0)
        throw std::invalid_argument("float64 blob size is not a multiple of 8");
    return bytes.size() / 8;
}

void decode_f64(std::span<const std::uint8_t> bytes, std::size_t first, std::size_t stride,
                std::vector<double>& out) {
    if (stride == 0) throw std::invalid_argument("decode_f64: stride must be positive");
    const std::size_t n = f64_count(bytes);
    if (first >= n) return;
    if (stride == 1 && std::endian::native == std::endian::little) {
        const std::size_t start = out.size();
        out.resize(start + (n - first));
        std::memcpy(out.data() + start, bytes.data() + 8 * first, 8 * (n - first));
        return;
    }
    out.reserve(out.size() + (n - first + stride - 1) / stride);
    for (std::size_t i = first; i < n; i += stride) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, bytes.data() + 8 * i, 8);
        out.push_back(std::bit_cast<double>(to_little_endian(bits)));
    }
}

} // namespace vsl::db
