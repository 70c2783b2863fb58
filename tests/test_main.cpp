// Shared main for every test binary: prints the ISA the run uses, so that a
// log of `DOME_ISA=... ctest` says which kernels it tested.
#include <gtest/gtest.h>

#include <cstdio>

#include "dome/engine/isa.hpp"

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  std::printf("dome: kernels for ISA %s\n", dome::isa_name(dome::active_isa()));
  return RUN_ALL_TESTS();
}
