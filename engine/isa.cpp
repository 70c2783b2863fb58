#include "dome/engine/isa.hpp"

#include <cstdlib>

#include "dome/engine/error.hpp"

namespace dome {

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::Scalar:
      return "scalar";
    case Isa::Avx2:
      return "avx2";
    case Isa::Avx512:
      return "avx512";
  }
  return "?";
}

Isa isa_from_name(const std::string& name) {
  if (name == "scalar") return Isa::Scalar;
  if (name == "avx2") return Isa::Avx2;
  if (name == "avx512") return Isa::Avx512;
  throw Error("unknown ISA '" + name + "' (use scalar, avx2 or avx512)");
}

bool cpu_supports(Isa isa) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  switch (isa) {
    case Isa::Scalar:
      return true;
    case Isa::Avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::Avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }
  return false;
#else
  return isa == Isa::Scalar;
#endif
}

Isa best_supported_isa() {
  if (cpu_supports(Isa::Avx512)) return Isa::Avx512;
  if (cpu_supports(Isa::Avx2)) return Isa::Avx2;
  return Isa::Scalar;
}

namespace {
Isa resolve_active_isa() {
  const char* env = std::getenv("DOME_ISA");
  if (!env || !*env) return best_supported_isa();
  const Isa isa = isa_from_name(env);
  if (!cpu_supports(isa))
    throw Error(std::string("DOME_ISA=") + env + " but this CPU does not support it");
  return isa;
}
}  // namespace

Isa active_isa() {
  static const Isa isa = resolve_active_isa();
  return isa;
}

}  // namespace dome
