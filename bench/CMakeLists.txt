# Stand-alone DEM benchmark (needs only the particles library): dem_bench [N] [steps] [threads]
add_executable(dem_bench dem_bench_main.cpp)
target_link_libraries(dem_bench PRIVATE granmix_particles)

# How steady this machine's cores are (fast and slow phases, barrier waits): vcpu_modes [seconds] [threads]
add_executable(vcpu_modes vcpu_modes.cpp)
target_include_directories(vcpu_modes PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vcpu_modes PRIVATE OpenMP::OpenMP_CXX)

# One core's memory bandwidth (read and triad GB/s), the floor under the large-N cost: bandwidth [MiB] [rounds]
add_executable(bandwidth bandwidth.cpp)
