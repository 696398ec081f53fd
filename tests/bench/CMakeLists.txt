# Google Benchmark targets; run e.g. build/sjacert_bench --benchmark_filter=Simulation
add_executable(sjacert_bench
  bench_envelope.cpp
  bench_gain_optimization.cpp
  bench_certification.cpp
  bench_simulation.cpp
  bench_region.cpp
  bench_review.cpp)
target_link_libraries(sjacert_bench PRIVATE sjacert::analysis sjacert::reports benchmark::benchmark sjacert_test_support)
