find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per *_test.cpp, named after its folder and file (tests/core/impulse_test.cpp
# -> core_impulse_test), so a test per concept shows up by name in CTest.
file(GLOB_RECURSE SCATTER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${SCATTER_TEST_SOURCES})
  file(RELATIVE_PATH relative ${CMAKE_CURRENT_SOURCE_DIR} ${source})
  string(REPLACE "/" "_" name ${relative})
  string(REPLACE ".cpp" "" name ${name})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE scatter::scatter GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SCATTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SCATTER_BINARY="$<TARGET_FILE_DIR:scatter>/scatter")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  if(TARGET scatter)
    add_dependencies(${name} scatter)
  endif()
endforeach()
