add_library(scatter_io
  json_output.cpp
  mesh_header_check.cpp
  mesh_import.cpp
  number_format.cpp
  output_writers.cpp
  scene.cpp
  trajectory_svg.cpp
)
find_package(assimp REQUIRED)
target_link_libraries(scatter_io PUBLIC scatter_core nlohmann_json::nlohmann_json PRIVATE assimp::assimp)
target_compile_options(scatter_io PRIVATE ${SCATTER_WARNINGS})
