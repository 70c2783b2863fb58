// IEEE 754 binary16 <-> binary32 conversion for fp16 storage on disk
// (portable, no F16C needed: it runs once at load time).
#pragma once

#include <cstdint>

namespace dome {

float half_to_float(uint16_t h);
uint16_t float_to_half(float f);  // round to nearest even

}  // namespace dome
