add_library(scatter_io
  json_output.cpp
  number_format.cpp
  output_writers.cpp
  scene.cpp
  trajectory_svg.cpp
)
target_link_libraries(scatter_io PUBLIC scatter_core nlohmann_json::nlohmann_json)
target_compile_options(scatter_io PRIVATE ${SCATTER_WARNINGS})
