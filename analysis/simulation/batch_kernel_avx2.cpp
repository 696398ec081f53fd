// The batched RK4 kernel for AVX2 (built with -mavx2).
#define SJACERT_BATCH_ENTRY run_avx2
#define SJACERT_BATCH_WIDTH 4
#include "analysis/simulation/batch_kernel_impl.hpp"
