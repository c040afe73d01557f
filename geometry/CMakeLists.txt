add_library(scatter_geometry
  bounding_volumes.cpp
  canal_contact.cpp
  canal_surface.cpp
  chain_contact.cpp
  enclosing_sphere.cpp
  fcl_geometry.cpp
  mesh_bounds.cpp
  mesh_profile.cpp
  mesh_topology.cpp
  prefilter_batch.cpp
  revolution_profile.cpp
  spatial_order.cpp
  sphere_chain.cpp
  triangle_mesh.cpp
)
target_include_directories(scatter_geometry PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(scatter_geometry PUBLIC Eigen3::Eigen PRIVATE fcl)
target_compile_options(scatter_geometry PRIVATE ${SCATTER_WARNINGS})
