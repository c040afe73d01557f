# The generator of the bundled meshes (meshes/README.md). A test regenerates them and checks
# that the committed files are byte for byte what it writes: the provenance is reproducible.
add_executable(make_meshes make_meshes.cpp)
target_compile_options(make_meshes PRIVATE ${SCATTER_WARNINGS})
if(SCATTER_BUILD_TESTS)
  add_test(NAME meshes_generator_reproduces_bundled_meshes
           COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:make_meshes>
                   -DSOURCE=${PROJECT_SOURCE_DIR}/meshes -DWORK=${CMAKE_CURRENT_BINARY_DIR}/regenerated
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_meshes.cmake)
endif()
