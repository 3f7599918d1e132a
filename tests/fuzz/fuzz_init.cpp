// libFuzzer's start-up hook, linked into every harness: quiet output (fuzz_support.hpp).
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  burden::fuzz::quiet_output();
  return 0;
}
