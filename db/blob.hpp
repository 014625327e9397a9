#pragma once
// Byte blobs and the float64 column encoding used for series and reference data.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vsl::db {

/// Raw bytes as stored in a BLOB column.
using Blob = std::vector<std::uint8_t>;

/// Appends `values` to `out` as little-endian IEEE-754 float64 (8 bytes each, bit-exact).
void encode_f64(std::span<const double> values, Blob& out);

/// Number of float64 values in a blob made by encode_f64 (throws std::invalid_argument when
/// its size is not a multiple of 8).
std::size_t f64_count(std::span<const std::uint8_t> bytes);

/// Appends the values at indices first, first + stride, ... (< f64_count(bytes)) to `out`.
void decode_f64(std::span<const std::uint8_t> bytes, std::size_t first, std::size_t stride,
                std::vector<double>& out);

} // namespace vsl::db
