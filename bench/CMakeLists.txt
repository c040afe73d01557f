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

# Benchmarks of issue 3 (mesh bodies): BVH kinds, the service's overhead on a mesh pair, the
# prefilters' worth for elongated meshes, memory of 72,200 bodies sharing one mesh, and the
# import of a 100,000-triangle STL against assimp's own read. A second binary, as it links
# assimp for the import peer. Rerun: build/bench/scatter_mesh_bench --benchmark_repetitions=15
#   --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
find_package(assimp REQUIRED)
add_executable(scatter_mesh_bench
  poses.cpp
  mesh_bench.cpp
)
target_include_directories(scatter_mesh_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(scatter_mesh_bench PRIVATE
  SCATTER_MESH_DIR="${PROJECT_SOURCE_DIR}/meshes")
target_link_libraries(scatter_mesh_bench PRIVATE scatter::scatter fcl assimp::assimp
  benchmark::benchmark_main)
target_compile_options(scatter_mesh_bench PRIVATE ${SCATTER_WARNINGS})

# Benchmarks of issue 5 (first step): the grid broadphase + relative distance test against
# FCL's DynamicAABBTree managers on N = 10^3, 10^4, 72,200 spheres, ~0.5 touching neighbours.
# Rerun: build/bench/scatter_broadphase_bench --benchmark_repetitions=5
#   --benchmark_report_aggregates_only=true
add_executable(scatter_broadphase_bench
  poses.cpp
  broadphase_bench.cpp
)
target_include_directories(scatter_broadphase_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_broadphase_bench PRIVATE scatter::scatter fcl
  benchmark::benchmark_main)
target_compile_options(scatter_broadphase_bench PRIVATE ${SCATTER_WARNINGS})

# Benchmarks of issue 4 item 5 (time-step safety): the tunnelling check's cost per step on a
# sparse scene against the end-of-step collide, and the continuous check's large steps
# against the small steps they replace. Rerun: build/bench/scatter_time_step_bench
#   --benchmark_repetitions=9 --benchmark_enable_random_interleaving=true
#   --benchmark_report_aggregates_only=true
add_executable(scatter_time_step_bench
  poses.cpp
  time_step_bench.cpp
)
target_include_directories(scatter_time_step_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_time_step_bench PRIVATE scatter::scatter benchmark::benchmark_main)
target_compile_options(scatter_time_step_bench PRIVATE ${SCATTER_WARNINGS})
# Benchmarks of issue 5 (scale): a whole collision step at N = 10^3 .. 10^6, spheres and
# 12-sphere chains, scatter on 1 and 2 threads against FCL's DynamicAABBTree managers and
# Bullet's btCollisionWorld (double-precision libraries, benchmark only: built with the Bullet
# peer when libbullet-dev is installed), and the service's share of a host step.
# Run them all, with the plot: scripts/bench-scale (see docs/performance.md).
add_executable(scatter_scale_bench
  core_round_trip.cpp
  poses.cpp
  scale_scene.cpp
  scale_peers.cpp
  scale_bench.cpp
)
target_include_directories(scatter_scale_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_scale_bench PRIVATE scatter::scatter fcl benchmark::benchmark_main)
target_compile_options(scatter_scale_bench PRIVATE ${SCATTER_WARNINGS})
# The cost of moving cache lines between CPUs 0 and 1 (bench/cache_line_probe.cpp), which
# decides what two threads gain on the 2-vCPU VM (docs/performance.md).
# Run: build/bench/scatter_cache_line_probe
find_package(Threads REQUIRED)
add_executable(scatter_cache_line_probe core_round_trip.cpp cache_line_probe.cpp)
target_include_directories(scatter_cache_line_probe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_cache_line_probe PRIVATE Threads::Threads)
target_compile_options(scatter_cache_line_probe PRIVATE ${SCATTER_WARNINGS})
# What two threads gain when they share nothing: the scale scene cut in two by space, each
# half a one-thread service, both at once (bench/two_domain_probe.cpp, docs/performance.md).
# Run: build/bench/scatter_two_domain_probe [bodies] [chains 0|1] [steps] [rounds]
add_executable(scatter_two_domain_probe core_round_trip.cpp poses.cpp scale_scene.cpp
                                        two_domain_probe.cpp)
target_include_directories(scatter_two_domain_probe PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_two_domain_probe PRIVATE scatter::scatter Threads::Threads)
target_compile_options(scatter_two_domain_probe PRIVATE ${SCATTER_WARNINGS})
find_package(Bullet QUIET)
find_path(SCATTER_BULLET_INCLUDE btBulletCollisionCommon.h PATH_SUFFIXES bullet)
find_library(SCATTER_BULLET_COLLISION BulletCollision-float64)
find_library(SCATTER_BULLET_MATH LinearMath-float64)
if(BULLET_FOUND AND SCATTER_BULLET_INCLUDE AND SCATTER_BULLET_COLLISION AND SCATTER_BULLET_MATH)
  target_include_directories(scatter_scale_bench SYSTEM PRIVATE ${SCATTER_BULLET_INCLUDE})
  target_compile_definitions(scatter_scale_bench PRIVATE SCATTER_HAVE_BULLET BT_USE_DOUBLE_PRECISION)
  target_link_libraries(scatter_scale_bench PRIVATE ${SCATTER_BULLET_COLLISION} ${SCATTER_BULLET_MATH})
else()
  message(STATUS "Bullet (libbullet-dev, -float64 libraries) not found: no Bullet peer in scatter_scale_bench")
endif()
# Benchmarks of issue 4: the canal surface's element test against sphere chains of 4 to 128
# spheres and FCL mesh-mesh on the same poses. Rerun: build/bench/scatter_canal_bench
#   --benchmark_repetitions=9 --benchmark_enable_random_interleaving=true
#   --benchmark_report_aggregates_only=true
add_executable(scatter_canal_bench
  poses.cpp
  canal_bench.cpp
)
target_include_directories(scatter_canal_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_canal_bench PRIVATE scatter::scatter fcl benchmark::benchmark_main)
target_compile_options(scatter_canal_bench PRIVATE ${SCATTER_WARNINGS})

# The geometry-comparison report of issue 4 (not a Google Benchmark suite: a report generator
# that times its models in interleaved rounds). Writes the generated part of docs/accuracy.md
# and docs/accuracy-pareto.svg. Rerun: scripts/accuracy
add_executable(scatter_accuracy
  accuracy_models.cpp
  accuracy_report.cpp
)
target_include_directories(scatter_accuracy PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_accuracy PRIVATE scatter::scatter fcl benchmark::benchmark)
target_compile_options(scatter_accuracy PRIVATE ${SCATTER_WARNINGS})

# Smoke runs of the bench binaries in CTest: not timings (a few benchmarks each, at the
# shortest time the bench allows), but the benches' own checks. Each paired bench compares its
# paths' answers before timing them (the batch forms against the one-pair tests, the service
# against fcl::collide, the two BVH fitters' trees) and reports SkipWithError when they differ;
# that, a crash, or a filter that matches nothing fails the test. About 8 s in all.
if(SCATTER_BUILD_TESTS)
  function(scatter_bench_smoke name target filter)
    add_test(NAME bench_smoke_${name}
             COMMAND ${target} --benchmark_min_time=0.01 --benchmark_filter=${filter})
    set_tests_properties(bench_smoke_${name} PROPERTIES
      FAIL_REGULAR_EXPRESSION "ERROR OCCURRED;Failed to match any benchmarks" LABELS bench_smoke)
  endfunction()
  scatter_bench_smoke(hierarchy scatter_bench ".")
  scatter_bench_smoke(mesh scatter_mesh_bench
    "BM_Paired_PrefilterWorth|BM_Paired_ServiceOverhead/mix:1|BM_Paired_BvhFitCollide/mix:1|BM_Mesh_Prefilters/mesh:0/placement:0")
  scatter_bench_smoke(broadphase scatter_broadphase_bench "bodies:1000$")
  scatter_bench_smoke(time_step scatter_time_step_bench ".")
  scatter_bench_smoke(canal scatter_canal_bench ".")
  scatter_bench_smoke(scale scatter_scale_bench "bodies:1000/")
  add_test(NAME bench_smoke_two_domain_probe COMMAND scatter_two_domain_probe 3000 0 5 1)
  set_tests_properties(bench_smoke_two_domain_probe PROPERTIES LABELS bench_smoke)
endif()
