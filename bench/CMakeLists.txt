# Benchmarks of issue 2: one binary, scatter_bench, with every stage of the decision hierarchy
# and its FCL peers in the same run, so ratios are taken on the same machine at the same time.
# Built with the project's flags (-O2, -ffp-contract=off, no -march): the figures are those of
# the library as shipped. Rerun: build/bench/scatter_bench --benchmark_repetitions=9
#   --benchmark_report_aggregates_only=true   (see docs/performance.md)
add_executable(scatter_bench
  poses.cpp
  prefilter_bench.cpp
  element_bench.cpp
  impulse_bench.cpp
  service_bench.cpp
)
target_include_directories(scatter_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_bench PRIVATE scatter::scatter fcl benchmark::benchmark_main)
target_compile_options(scatter_bench PRIVATE ${SCATTER_WARNINGS})
