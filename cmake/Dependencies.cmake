# Every dependency comes from a Debian package; a missing one stops configure
# with the package to install (./bootstrap installs them all).
function(bc_require found what package)
  if(NOT ${found})
    message(FATAL_ERROR "bcstation: ${what} not found; install the Debian package '${package}' "
                        "(apt-get install ${package}, or run ./bootstrap)")
  endif()
endfunction()

find_package(Threads REQUIRED)

find_package(Eigen3 3.3 QUIET NO_MODULE)
bc_require(Eigen3_FOUND "Eigen 3" libeigen3-dev)

# OpenCV: the four modules the station uses, each from its own Debian package
# (libopencv-dev would bring every module, VTK among them). Debian ships
# OpenCV's CMake package only in libopencv-dev, so each module's header and
# library are looked up here.
set(OpenCV_LIBS "")
foreach(module core imgproc imgcodecs videoio)
  find_path(BC_OPENCV_${module}_HEADER opencv2/${module}.hpp PATH_SUFFIXES opencv4)
  find_library(BC_OPENCV_${module}_LIBRARY opencv_${module})
  bc_require(BC_OPENCV_${module}_HEADER "OpenCV ${module} (header)" libopencv-${module}-dev)
  bc_require(BC_OPENCV_${module}_LIBRARY "OpenCV ${module} (library)" libopencv-${module}-dev)
  list(APPEND OpenCV_LIBS ${BC_OPENCV_${module}_LIBRARY})
endforeach()
set(OpenCV_INCLUDE_DIRS ${BC_OPENCV_core_HEADER})

find_package(PkgConfig QUIET)
bc_require(PKG_CONFIG_FOUND "pkg-config" pkg-config)
pkg_check_modules(SQLITE3 QUIET IMPORTED_TARGET sqlite3)
bc_require(SQLITE3_FOUND "SQLite 3" libsqlite3-dev)

set(CURSES_NEED_WIDE TRUE)
set(CURSES_NEED_NCURSES TRUE)
find_package(Curses QUIET)
bc_require(CURSES_FOUND "ncurses (wide)" libncurses-dev)

find_package(CLI11 QUIET CONFIG)
bc_require(CLI11_FOUND "CLI11" libcli11-dev)

find_package(nlohmann_json 3 QUIET CONFIG)
bc_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

# robomimic datasets (formats/robomimic_hdf5): Debian's serial HDF5, C API.
# FindHDF5 probes its C component with a C compiler.
enable_language(C)
find_package(HDF5 QUIET COMPONENTS C)
bc_require(HDF5_FOUND "HDF5 (C library)" libhdf5-dev)

# Figures (reports/figure): PLplot's C API; its svg driver comes with the
# library, pngcairo with plplot-driver-cairo (checked at run time).
pkg_check_modules(PLPLOT QUIET IMPORTED_TARGET plplot)
bc_require(PLPLOT_FOUND "PLplot (C library)" libplplot-dev)

# The float GEMMs of training and inference (engine/nn/gemm.hpp): OpenBLAS,
# single-threaded per call. Debian's libopenblas-dev installs it as the system
# BLAS (libblas.so.3 and liblapack.so.3 then resolve to it). Off: Eigen alone.
if(BCSTATION_OPENBLAS)
  pkg_check_modules(OPENBLAS QUIET openblas)
  bc_require(OPENBLAS_FOUND "OpenBLAS" libopenblas-dev)
endif()

if(BCSTATION_TESTS)
  find_package(GTest QUIET CONFIG)
  bc_require(GTest_FOUND "GoogleTest" libgtest-dev)
endif()

# One static library per layer folder. A layer with no sources yet is an
# interface target, so the tree configures while a layer is being built up.
function(bc_layer_library name)
  set(sources ${ARGN})
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
    set(${name}_KIND PUBLIC PARENT_SCOPE)
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR})
    set(${name}_KIND INTERFACE PARENT_SCOPE)
  endif()
endfunction()
