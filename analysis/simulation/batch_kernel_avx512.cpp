// The batched RK4 kernel for AVX-512 (built with -mavx512f).
#define SJACERT_BATCH_ENTRY run_avx512
#define SJACERT_BATCH_WIDTH 8
#include "analysis/simulation/batch_kernel_impl.hpp"
