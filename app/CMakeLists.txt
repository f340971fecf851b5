# app: the granmix program. schema/ (the TOML case and its validation), run/ (the runner that
# calls the modules), report/ (report folder, plots, pictures), sweep/ (sweeps of a case), cli/
# (commands, main, version). One library, granmix_app, for the program, the tests and the fuzzer.
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/cli/main.cpp)
# version.cpp: rewritten at every build when the commit changed (cmake/GitCommit.cmake).
add_custom_target(granmix_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/cli/version.cpp.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  VERBATIM)
add_library(granmix_app STATIC ${sources} ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_dependencies(granmix_app granmix_git_commit)
target_include_directories(granmix_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granmix_app PUBLIC granmix_compare granmix_analysis granmix_interface granmix_continuum
  granmix_particles granmix_common tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
  granmix_cairo OpenMP::OpenMP_CXX)

add_executable(granmix cli/main.cpp)
target_link_libraries(granmix PRIVATE granmix_app)
set_target_properties(granmix PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
