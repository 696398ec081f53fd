// The batched RK4 kernel for the x86-64 baseline (SSE2) or any other target.
#define SJACERT_BATCH_ENTRY run_generic
#define SJACERT_BATCH_WIDTH 2
#include "analysis/simulation/batch_kernel_impl.hpp"
