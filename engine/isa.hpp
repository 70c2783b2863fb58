// Instruction-set selection. The library is compiled for baseline x86-64;
// SIMD kernels live in files compiled with their own flags and are only
// called after the CPU has been checked here. DOME_ISA=scalar|avx2|avx512
// forces a path (an unsupported one is an error, never a silent fallback).
#pragma once

#include <string>

namespace dome {

enum class Isa { Scalar, Avx2, Avx512 };

const char* isa_name(Isa isa);
Isa isa_from_name(const std::string& name);  // throws dome::Error

bool cpu_supports(Isa isa);
Isa best_supported_isa();
// DOME_ISA if set (checked against the CPU), else the best supported. Read
// once, at first use.
Isa active_isa();

}  // namespace dome
