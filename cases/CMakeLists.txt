# cases: the TOML case schema and validation, the runner, sweeps, reports and the granmix program.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# version.cpp: rewritten at every build when the commit changed (cmake/GitCommit.cmake).
add_custom_target(granmix_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  VERBATIM)
add_library(granmix_cases STATIC ${sources} ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_dependencies(granmix_cases granmix_git_commit)
target_include_directories(granmix_cases PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granmix_cases PUBLIC granmix_analysis granmix_interface granmix_continuum
  granmix_particles tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
  granmix_cairo OpenMP::OpenMP_CXX)

add_executable(granmix main.cpp)
target_link_libraries(granmix PRIVATE granmix_cases)
set_target_properties(granmix PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
