# analysis/simulation: closed loop, scalar and batched simulation, the sampled-data loop and its robustness, Monte Carlo, failure-probability bounds, the RK4 step check, peaks against the physical limits.
sjacert_library(simulation FOLDER analysis/simulation
  SOURCES
    batch_closed_loop.cpp
    batch_kernel_generic.cpp
    batch_simulation.cpp
    closed_loop.cpp
    distributed_items.cpp
    failure_demonstration.cpp
    failure_probability.cpp
    linear_split.cpp
    loop_margins.cpp
    monte_carlo.cpp
    physical_limits.cpp
    sampled_data.cpp
    sampled_robustness.cpp
    simulation.cpp
    step_stability.cpp
  INTERNAL_HEADERS batch_kernel_impl.hpp run_record.hpp)
target_link_libraries(sjacert_simulation PUBLIC sjacert::model sjacert::solvers PRIVATE fmt::fmt)

# The batched simulation kernel (batch_kernel_impl.hpp) is compiled once per instruction set and
# chosen at run time (batch_simulation.cpp).  No file of the kernel or of the scalar path it
# reproduces (simulate()) may fuse multiply-adds, or the variants and the two paths would not
# perform exactly the same operations (GCC contracts a*b + c into an FMA whenever the target has
# one, -std=c++20 or not).  -fno-math-errno changes no value; it lets sqrt be the vector
# instruction.
set(SJACERT_NO_CONTRACT -ffp-contract=off)
set_source_files_properties(closed_loop.cpp simulation.cpp sampled_data.cpp batch_closed_loop.cpp batch_simulation.cpp
  PROPERTIES COMPILE_OPTIONS "${SJACERT_NO_CONTRACT}")
set_source_files_properties(batch_kernel_generic.cpp
  PROPERTIES COMPILE_OPTIONS "${SJACERT_NO_CONTRACT};-fno-math-errno")
# SJACERT_BATCH_ISA_VARIANTS=OFF builds the baseline variant only: the sanitizer build does, since
# the variants are one source compiled three times (the tests compare whichever are present, and
# under the sanitizers each variant costs minutes to compile).
include(CheckCXXCompilerFlag)
if(SJACERT_BATCH_ISA_VARIANTS)
  check_cxx_compiler_flag(-mavx512f SJACERT_CXX_HAS_AVX512F)
  check_cxx_compiler_flag(-mavx2 SJACERT_CXX_HAS_AVX2)
else()
  set(SJACERT_CXX_HAS_AVX512F OFF)
  set(SJACERT_CXX_HAS_AVX2 OFF)
endif()
if(SJACERT_CXX_HAS_AVX512F)
  target_sources(sjacert_simulation PRIVATE batch_kernel_avx512.cpp)
  set_source_files_properties(batch_kernel_avx512.cpp
    PROPERTIES COMPILE_OPTIONS "${SJACERT_NO_CONTRACT};-fno-math-errno;-mavx512f")
  target_compile_definitions(sjacert_simulation PRIVATE SJACERT_BATCH_AVX512)
endif()
if(SJACERT_CXX_HAS_AVX2)
  target_sources(sjacert_simulation PRIVATE batch_kernel_avx2.cpp)
  set_source_files_properties(batch_kernel_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "${SJACERT_NO_CONTRACT};-fno-math-errno;-mavx2")
  target_compile_definitions(sjacert_simulation PRIVATE SJACERT_BATCH_AVX2)
endif()
