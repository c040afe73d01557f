add_library(scatter_core
  broadphase.cpp
  pair_list.cpp
  near_pairs.cpp
  collision_service.cpp
  element_test.cpp
  host_integrator.cpp
  huge_page_allocator.cpp
  impulse.cpp
  mass_properties.cpp
  mesh_body.cpp
  shape.cpp
  simulation.cpp
  thread_pool.cpp
  time_step_safety.cpp
)
target_link_libraries(scatter_core PUBLIC scatter_geometry)
target_compile_options(scatter_core PRIVATE ${SCATTER_WARNINGS})
