cmake_minimum_required(VERSION 3.18)
project(PDEM VERSION 0.1.0 LANGUAGES CXX)

# PDEM: hybrid peridynamics / DEM styles for stock LAMMPS, loaded with `plugin load`.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(PDEM_BUILD_TESTS "Build the GoogleTest suite (needs googletest)" ON)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(PDEMHost)

# Every PDEM object is compiled for exactly one host: its headers, its MPI, its integer sizes.
add_library(pdem_host INTERFACE)
target_include_directories(pdem_host INTERFACE "${LAMMPS_INCLUDE_DIR}" "${PDEM_MPI_INCLUDE_DIR}")
target_compile_definitions(pdem_host INTERFACE ${LAMMPS_SIZE_DEFINE} OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)

# Serial HDF5 (Debian's libhdf5-dev) for fix pdem/damage: rank 0 writes what the ranks gather.
find_path(PDEM_HDF5_INCLUDE_DIR hdf5.h PATH_SUFFIXES hdf5/serial)
find_library(PDEM_HDF5_LIBRARY NAMES hdf5_serial hdf5 PATH_SUFFIXES hdf5/serial)
if(NOT PDEM_HDF5_INCLUDE_DIR OR NOT PDEM_HDF5_LIBRARY)
  message(FATAL_ERROR "PDEM: could not find HDF5 (hdf5.h, libhdf5): install libhdf5-dev")
endif()

# Eigen (Debian's libeigen3-dev) for the 3x3 tensor algebra of the field computes.
find_package(Eigen3 3.3 NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "PDEM: could not find Eigen 3 (Eigen3Config.cmake): install libeigen3-dev")
endif()

# Pure physics laws: header-only, no LAMMPS.
add_library(pdem_laws INTERFACE)
target_include_directories(pdem_laws INTERFACE "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(pdem_laws INTERFACE Eigen3::Eigen)

# The lattice-row bond loop: no LAMMPS either, so the law tests run it too. It vectorises only
# without errno from sqrt and without trapping comparisons (neither is used: PD forces never test
# errno or FP exceptions). Its AVX2 and AVX-512 copies contract to FMA: row bonds are evaluated
# once for both ends (see pmb_rows.cpp).
add_library(pdem_rows OBJECT ${PROJECT_SOURCE_DIR}/src/pd/pmb_rows.cpp)
target_include_directories(pdem_rows PUBLIC "${PROJECT_SOURCE_DIR}/src")
set_target_properties(pdem_rows PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(pdem_rows PRIVATE -Wall -Wextra -Wno-unused-parameter
  -fno-math-errno -fno-trapping-math -fopenmp-simd -ffp-contract=fast)

set(PDEM_STYLE_SOURCES
  ${PROJECT_SOURCE_DIR}/src/pd/fix_pdem_bonds.cpp
  ${PROJECT_SOURCE_DIR}/src/pd/pair_pdem_pmb.cpp
  ${PROJECT_SOURCE_DIR}/src/pd/bonded_pair.cpp
  ${PROJECT_SOURCE_DIR}/src/pd/bonded_pair_families.cpp
  ${PROJECT_SOURCE_DIR}/src/pd/bonded_pair_list.cpp
  ${PROJECT_SOURCE_DIR}/src/pd/pair_pdem_lps.cpp
  ${PROJECT_SOURCE_DIR}/src/pd/pair_pdem_pmb_rows.cpp
  ${PROJECT_SOURCE_DIR}/src/analysis/compute_pdem_damage_atom.cpp
  ${PROJECT_SOURCE_DIR}/src/analysis/compute_pdem_fields_atom.cpp
  ${PROJECT_SOURCE_DIR}/src/analysis/compute_pdem_fragments.cpp
  ${PROJECT_SOURCE_DIR}/src/contact/fix_pdem_contacts.cpp
  ${PROJECT_SOURCE_DIR}/src/contact/pair_pdem_hertz_mindlin.cpp
  ${PROJECT_SOURCE_DIR}/src/contact/fix_pdem_wall.cpp
  ${PROJECT_SOURCE_DIR}/src/contact/pair_pdem_short_range.cpp
  ${PROJECT_SOURCE_DIR}/src/fix/fix_pdem_adapt.cpp
  ${PROJECT_SOURCE_DIR}/src/fix/fix_pdem_damage.cpp
  ${PROJECT_SOURCE_DIR}/src/fix/fix_pdem_guard.cpp
)

# pdem_add_plugin(<target> <output name> <host version number to record>)
function(pdem_add_plugin target output host_num_version)
  add_library(${target} MODULE ${PROJECT_SOURCE_DIR}/src/plugin/pdem_plugin.cpp ${PDEM_STYLE_SOURCES}
    $<TARGET_OBJECTS:pdem_rows>)
  target_link_libraries(${target} PRIVATE pdem_host pdem_laws "${PDEM_HDF5_LIBRARY}")
  target_include_directories(${target} PRIVATE "${PDEM_HDF5_INCLUDE_DIR}")
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/src")
  target_compile_definitions(${target} PRIVATE
    PDEM_VERSION="${PROJECT_VERSION}"
    PDEM_HOST_NUM_VERSION=${host_num_version}
    PDEM_HOST_VERSION_STRING="${LAMMPS_VERSION_STRING}")
  # No FMA contraction: pair forces rely on mirrored evaluations being bitwise opposite.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter -ffp-contract=off)
  # No link against liblammps: its symbols resolve when LAMMPS dlopens the plugin.
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME "${output}" SUFFIX ".so"
    LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
endfunction()

# The `*plugin.so` name lets LAMMPS_PLUGIN_PATH auto-load it at LAMMPS start-up.
pdem_add_plugin(pdemplugin pdemplugin ${LAMMPS_NUM_VERSION})

string(REPLACE ";" " " PDEM_MPIEXEC_FLAGS_STRING "${PDEM_MPIEXEC_FLAGS}")
# Launcher settings for tools/pdem-lmp: which lmp, which mpirun, where the plugin is.
file(WRITE "${PROJECT_BINARY_DIR}/pdem-host.env"
  "PDEM_LMP='${LAMMPS_LMP}'\nPDEM_MPIEXEC='${PDEM_MPIEXEC}'\nPDEM_PLUGIN_DIR='${PROJECT_BINARY_DIR}'\n"
  "PDEM_MPIEXEC_FLAGS='${PDEM_MPIEXEC_FLAGS_STRING}'\n"
  "PDEM_HOST_VERSION='${LAMMPS_VERSION_STRING}'\n")

if(PDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(unittest)
endif()
