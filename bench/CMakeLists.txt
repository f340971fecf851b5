# Stand-alone DEM benchmark (needs only the particles library): dem_bench [N] [steps] [threads]
add_executable(dem_bench dem_bench_main.cpp)
target_link_libraries(dem_bench PRIVATE granmix_particles)
