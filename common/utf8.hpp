#pragma once
// Whether bytes are UTF-8 text (RFC 3629: no overlong forms, no surrogates, nothing past
// U+10FFFF). Text that arrives outside a JSON body (a query parameter, a CSV header) is stored
// and served back in JSON, which holds only UTF-8. Header only, below every layer.
#include <cstddef>
#include <string_view>

namespace vsl {

inline bool valid_utf8(std::string_view s) {
    std::size_t k = 0;
    while (k < s.size()) {
        const auto b = static_cast<unsigned char>(s[k]);
        if (b < 0x80) {
            ++k;
            continue;
        }
        int more = 0;
        unsigned lo = 0x80, hi = 0xBF; // the range of the first continuation byte
        if (b >= 0xC2 && b <= 0xDF) {
            more = 1;
        } else if (b >= 0xE0 && b <= 0xEF) {
            more = 2;
            if (b == 0xE0) lo = 0xA0; // overlong
            if (b == 0xED) hi = 0x9F; // surrogates
        } else if (b >= 0xF0 && b <= 0xF4) {
            more = 3;
            if (b == 0xF0) lo = 0x90; // overlong
            if (b == 0xF4) hi = 0x8F; // past U+10FFFF
        } else {
            return false;
        }
        if (s.size() - k <= static_cast<std::size_t>(more)) return false; // cut short
        for (int m = 1; m <= more; ++m) {
            const auto c = static_cast<unsigned char>(s[k + static_cast<std::size_t>(m)]);
            if (c < (m == 1 ? lo : 0x80) || c > (m == 1 ? hi : 0xBF)) return false;
        }
        k += static_cast<std::size_t>(more) + 1;
    }
    return true;
}

} // namespace vsl
