add_library(scatter_geometry
  bounding_volumes.cpp
  chain_contact.cpp
  orientation_test.cpp
  revolution_profile.cpp
  sphere_chain.cpp
)
target_include_directories(scatter_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scatter_geometry PUBLIC Eigen3::Eigen)
target_compile_options(scatter_geometry PRIVATE ${SCATTER_WARNINGS})
