#include "pred_side_values.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "pred_common.hpp"
#include "pred_kernels.hpp"

namespace loopfield::detail::pred {

void read_specials(const std::int8_t* ci, std::size_t n, SideStreams& side, std::vector<SpecialValue>& specials) {
    specials.clear();
    for_each_special(ci, n, [&](std::size_t i) {
        SpecialValue v;
        v.index = i;
        v.is_bin = ci[i] == code_varint;
        if (v.is_bin) {
            v.bin = unzigzag(side.varints.varint());
            if (v.bin <= -std::int64_t(varint_limit) || v.bin >= std::int64_t(varint_limit))
                side.varints.fail("pred unit's bin index " + std::to_string(v.bin) + " is out of range");
        } else {
            if (side.exact_index >= side.exact_count) side.varints.fail("pred unit's exact stream ends early");
            std::memcpy(&v.exact, side.exacts + 4 * side.exact_index++, 4);
            if (!std::isfinite(v.exact)) side.varints.fail("pred unit's exact value is not finite");
        }
        specials.push_back(v);
    });
}

}  // namespace loopfield::detail::pred
