#include "renderer/cpu_features.hpp"

namespace apparatus::renderer {

bool cpuHasAvx2() {
#if defined(APPARATUS_AVX2_LANES)
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
#else
  return false;
#endif
}

}  // namespace apparatus::renderer
