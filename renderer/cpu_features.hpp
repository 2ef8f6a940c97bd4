// The optional instruction sets the renderer uses, asked of the processor once.
//
// A few hot loops are compiled a second time for AVX2, without FMA, so that every operation
// rounds as the baseline SSE2 code's does; they run only where the processor has AVX2 and give
// the same bits as the baseline code (each is tested lane for lane against it), so a stimulus
// set rendered on any x86-64 processor is the same.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define APPARATUS_AVX2_LANES 1
#define APPARATUS_AVX2 __attribute__((target("avx2")))
#endif

namespace apparatus::renderer {

// Whether this processor runs the AVX2 versions (false where they are not compiled).
bool cpuHasAvx2();

// Which version a caller asks for: Auto takes AVX2 where the processor has it; Baseline is the
// SSE2 or scalar code (for tests that compare the two).
enum class SimdLanes { Auto, Baseline };

}  // namespace apparatus::renderer
