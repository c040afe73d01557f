add_executable(scatter
  commands.cpp
  import_command.cpp
  main.cpp
  progress_bar.cpp
)
target_link_libraries(scatter PRIVATE scatter_io CLI11::CLI11)
target_compile_options(scatter PRIVATE ${SCATTER_WARNINGS})
# The contract (docs/interface.md) puts the executable at build/scatter.
set_target_properties(scatter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
