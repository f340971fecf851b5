# granmix_module(<name> DEPS <targets...>): a static library from every .cpp in the folder.
# Headers are included as "module/file.hpp" from the repository root.
function(granmix_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(granmix_${name} STATIC ${sources})
  target_include_directories(granmix_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(granmix_${name} PUBLIC ${M_DEPS})
endfunction()
