# Every dependency is a Debian 12 package. A missing one stops configuration with the package
# name, so `apt-get install <name>` is the whole fix. scripts/deps installs them all.
include(FindPackageHandleStandardArgs)

macro(granmix_require found debian_package what)
  if(NOT ${found})
    message(FATAL_ERROR "granmix: ${what} not found. Install the Debian package: "
                        "apt-get install ${debian_package}   (or run scripts/deps)")
  endif()
endmacro()

find_package(OpenMP COMPONENTS CXX)
granmix_require(OpenMP_CXX_FOUND "libgomp1 (part of g++)" "OpenMP")

find_package(PkgConfig QUIET)

# SUNDIALS 6.4 (CVODE with its Newton and fixed-point solvers, serial N_Vector; the Newton
# matrix and its solver are the marker ODEs' own 2×2 blocks, interface/cvode_advector.cpp).
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h)
find_library(SUNDIALS_CVODE_LIB sundials_cvode)
find_library(SUNDIALS_NVEC_LIB sundials_nvecserial)
if(SUNDIALS_INCLUDE_DIR AND SUNDIALS_CVODE_LIB AND SUNDIALS_NVEC_LIB)
  set(SUNDIALS_FOUND TRUE)
  add_library(granmix_sundials INTERFACE)
  target_include_directories(granmix_sundials SYSTEM INTERFACE ${SUNDIALS_INCLUDE_DIR})
  target_link_libraries(granmix_sundials INTERFACE ${SUNDIALS_CVODE_LIB} ${SUNDIALS_NVEC_LIB})
endif()
granmix_require(SUNDIALS_FOUND libsundials-dev "SUNDIALS CVODE")

find_package(GSL)
granmix_require(GSL_FOUND libgsl-dev "GSL")

find_path(FFTW3_INCLUDE_DIR fftw3.h)
find_library(FFTW3_LIB fftw3)
if(FFTW3_INCLUDE_DIR AND FFTW3_LIB)
  add_library(granmix_fftw INTERFACE)
  target_include_directories(granmix_fftw SYSTEM INTERFACE ${FFTW3_INCLUDE_DIR})
  target_link_libraries(granmix_fftw INTERFACE ${FFTW3_LIB})
  set(FFTW3_FOUND TRUE)
endif()
granmix_require(FFTW3_FOUND libfftw3-dev "FFTW3")

find_package(Eigen3 3.3 QUIET NO_MODULE)
granmix_require(Eigen3_FOUND libeigen3-dev "Eigen3")

find_package(tomlplusplus 3 QUIET)
granmix_require(tomlplusplus_FOUND libtomlplusplus-dev "toml++")

find_package(CLI11 QUIET)
granmix_require(CLI11_FOUND libcli11-dev "CLI11")

find_package(nlohmann_json 3 QUIET)
granmix_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann-json")

find_path(CAIRO_INCLUDE_DIR cairo.h PATH_SUFFIXES cairo)
find_library(CAIRO_LIB cairo)
if(CAIRO_INCLUDE_DIR AND CAIRO_LIB)
  add_library(granmix_cairo INTERFACE)
  target_include_directories(granmix_cairo SYSTEM INTERFACE ${CAIRO_INCLUDE_DIR})
  target_link_libraries(granmix_cairo INTERFACE ${CAIRO_LIB})
  set(CAIRO_FOUND TRUE)
endif()
granmix_require(CAIRO_FOUND libcairo2-dev "cairo")

find_path(RANDOM123_INCLUDE_DIR Random123/philox.h)
granmix_require(RANDOM123_INCLUDE_DIR librandom123-dev "Random123")
add_library(granmix_random123 INTERFACE)
target_include_directories(granmix_random123 SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})

if(GRANMIX_TESTS)
  find_package(Catch2 2 QUIET)
  granmix_require(Catch2_FOUND catch2 "Catch2 v2")
  include(Catch)
endif()
