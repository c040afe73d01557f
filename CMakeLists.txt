cmake_minimum_required(VERSION 3.20)
project(scatter VERSION 0.1.0 LANGUAGES CXX)

option(SCATTER_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SCATTER_BUILD_BENCH "Build the Google Benchmark binaries" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 as the performance targets are quoted at -O2; no fast-math, and no FMA contraction,
# because contraction changes results between builds and breaks determinism (Box2D does the same).
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_options(-ffp-contract=off -fno-fast-math)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

set(SCATTER_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

add_subdirectory(geometry)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(apps/scatter)

add_library(scatter_all INTERFACE)
target_link_libraries(scatter_all INTERFACE scatter_io scatter_core scatter_geometry)
add_library(scatter::scatter ALIAS scatter_all)

if(SCATTER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(examples/embed)
add_subdirectory(meshes/generator)
if(SCATTER_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ not built")
  endif()
endif()

# Installable package, so a host 6DOF code can find_package(scatter) and link scatter::scatter.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(scatter_all PROPERTIES EXPORT_NAME scatter)
foreach(lib scatter_geometry scatter_core scatter_io)
  target_include_directories(${lib} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/scatter>)
endforeach()
install(TARGETS scatter_geometry scatter_core scatter_io scatter_all EXPORT scatterTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY geometry core io DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scatter
        FILES_MATCHING PATTERN "*.h")
install(EXPORT scatterTargets NAMESPACE scatter:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scatter)
configure_package_config_file(cmake/scatterConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/scatterConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scatter)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/scatterConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/scatterConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/scatterConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/scatter)
