# Locate the host LAMMPS that the plugin is compiled for.
#
# Three kinds of host, tried in this order:
#   1. LAMMPS_SOURCE_DIR  a LAMMPS source tree (headers in src/) plus LAMMPS_BINARY_DIR, its build folder
#   2. LAMMPS_ROOT        an install prefix (include/lammps, lib*/liblammps.so, bin/lmp)
#   3. PDEM_PYTHON        a Python with the stock wheel `lammps` installed (default: the project .venv)
#
# Results (cache-free, set in the caller's scope):
#   LAMMPS_INCLUDE_DIR  folder holding lammps.h, pointers.h, ...
#   LAMMPS_LIBRARY      liblammps shared library (used by the unit tests only; the plugin needs no link)
#   LAMMPS_LMP          the lmp executable
#   LAMMPS_NUM_VERSION  YYYYMMDD of the host, compared at `plugin load` time
#   LAMMPS_VERSION_STRING  e.g. "22 Jul 2025 - Update 4"
#   LAMMPS_SIZE_DEFINE  LAMMPS_SMALLBIG / LAMMPS_BIGBIG / LAMMPS_SMALLSMALL
#   PDEM_MPI_INCLUDE_DIR, PDEM_MPI_LIBRARY, PDEM_MPIEXEC  the MPI the host was built with
#   PDEM_MPIEXEC_FLAGS  flags that MPI launcher needs here (Open MPI: --oversubscribe, as root --allow-run-as-root)
#
# The wheel's own LAMMPSConfig.cmake resolves its prefix one level too high, so it is not used.

set(LAMMPS_SOURCE_DIR "" CACHE PATH "LAMMPS source tree to build against (with LAMMPS_BINARY_DIR)")
set(LAMMPS_BINARY_DIR "" CACHE PATH "Build folder of LAMMPS_SOURCE_DIR (holds liblammps.so and lmp)")
set(LAMMPS_ROOT "" CACHE PATH "Install prefix of a LAMMPS build to compile against")
set(PDEM_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH
    "Python interpreter whose site-packages hold the stock lammps wheel (default host)")

function(pdem_fail what)
  message(FATAL_ERROR "PDEM: could not find ${what}.\n"
    "Point the build at a host LAMMPS with one of\n"
    "  -DPDEM_PYTHON=/path/to/venv/bin/python   (stock wheel lammps[mpi]==2025.7.22.4.0; tools/pdem-setup makes .venv)\n"
    "  -DLAMMPS_ROOT=/install/prefix            (a LAMMPS installed with -DPKG_PLUGIN=on -DBUILD_SHARED_LIBS=on)\n"
    "  -DLAMMPS_SOURCE_DIR=/src/lammps -DLAMMPS_BINARY_DIR=/src/lammps/build")
endfunction()

# Parse `lmp -h`: version line, integer-size macro, installed packages, MPI vendor.
function(pdem_query_lmp lmp libdir)
  # The library folder goes on the search path in case the host's lmp carries no RPATH.
  execute_process(COMMAND ${CMAKE_COMMAND} -E env "LD_LIBRARY_PATH=${libdir}:$ENV{LD_LIBRARY_PATH}" "${lmp}" -h
    OUTPUT_VARIABLE help ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT help MATCHES "Large-scale Atomic/Molecular Massively Parallel Simulator - ([0-9]+) ([A-Za-z]+) ([0-9]+)([^\n]*)")
    message(FATAL_ERROR "PDEM: `${lmp} -h` did not print a LAMMPS version (rc=${rc}): ${err}")
  endif()
  set(day "${CMAKE_MATCH_1}")
  set(mon "${CMAKE_MATCH_2}")
  set(year "${CMAKE_MATCH_3}")
  set(LAMMPS_VERSION_STRING "${day} ${mon} ${year}${CMAKE_MATCH_4}" PARENT_SCOPE)
  set(months Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec)
  list(FIND months "${mon}" m)
  math(EXPR m "${m} + 1")
  math(EXPR num "${year} * 10000 + ${m} * 100 + ${day}")
  set(LAMMPS_NUM_VERSION "${num}" PARENT_SCOPE)
  foreach(size SMALLBIG BIGBIG SMALLSMALL)
    if(help MATCHES "-DLAMMPS_${size}")
      set(LAMMPS_SIZE_DEFINE "LAMMPS_${size}" PARENT_SCOPE)
    endif()
  endforeach()
  string(REGEX MATCH "Installed packages:[^\n]*\n\n([^\n]*\n)+" pkgs "${help}")
  if(NOT pkgs MATCHES "PLUGIN")
    message(FATAL_ERROR "PDEM: the host ${lmp} was built without the PLUGIN package; `plugin load` needs it "
      "(rebuild LAMMPS with -DPKG_PLUGIN=on).")
  endif()
  if(help MATCHES "MPICH")
    set(LAMMPS_MPI_VENDOR "MPICH" PARENT_SCOPE)
  elseif(help MATCHES "Open MPI")
    set(LAMMPS_MPI_VENDOR "OpenMPI" PARENT_SCOPE)
  else()
    set(LAMMPS_MPI_VENDOR "unknown" PARENT_SCOPE)
  endif()
endfunction()

if(LAMMPS_SOURCE_DIR)
  set(PDEM_HOST_KIND "source tree ${LAMMPS_SOURCE_DIR}")
  find_path(LAMMPS_INCLUDE_DIR pointers.h PATHS "${LAMMPS_SOURCE_DIR}/src" NO_DEFAULT_PATH)
  find_library(LAMMPS_LIBRARY NAMES lammps PATHS "${LAMMPS_BINARY_DIR}" NO_DEFAULT_PATH)
  find_program(LAMMPS_LMP NAMES lmp PATHS "${LAMMPS_BINARY_DIR}" NO_DEFAULT_PATH)
elseif(LAMMPS_ROOT)
  set(PDEM_HOST_KIND "install prefix ${LAMMPS_ROOT}")
  find_path(LAMMPS_INCLUDE_DIR pointers.h PATHS "${LAMMPS_ROOT}/include/lammps" NO_DEFAULT_PATH)
  find_library(LAMMPS_LIBRARY NAMES lammps PATHS "${LAMMPS_ROOT}/lib" "${LAMMPS_ROOT}/lib64" NO_DEFAULT_PATH)
  find_program(LAMMPS_LMP NAMES lmp PATHS "${LAMMPS_ROOT}/bin" NO_DEFAULT_PATH)
else()
  set(PDEM_HOST_KIND "stock wheel via ${PDEM_PYTHON}")
  if(NOT EXISTS "${PDEM_PYTHON}")
    pdem_fail("the Python interpreter ${PDEM_PYTHON}")
  endif()
  execute_process(COMMAND "${PDEM_PYTHON}" -c "import lammps, os; print(os.path.dirname(lammps.__file__))"
    OUTPUT_VARIABLE wheel_dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
  if(NOT rc EQUAL 0)
    pdem_fail("the `lammps` Python module in ${PDEM_PYTHON} (pip install \"lammps[mpi]==2025.7.22.4.0\")")
  endif()
  get_filename_component(venv_dir "${PDEM_PYTHON}" DIRECTORY)
  get_filename_component(venv_dir "${venv_dir}" DIRECTORY)
  find_path(LAMMPS_INCLUDE_DIR pointers.h PATHS "${wheel_dir}/include/lammps" NO_DEFAULT_PATH)
  find_file(LAMMPS_LIBRARY NAMES liblammps.so.0 liblammps.so PATHS "${wheel_dir}" NO_DEFAULT_PATH)
  # The venv's bin/lmp is a Python launcher that puts the pip-installed MPICH on LD_LIBRARY_PATH.
  find_program(LAMMPS_LMP NAMES lmp PATHS "${venv_dir}/bin" NO_DEFAULT_PATH)
  find_path(PDEM_MPI_INCLUDE_DIR mpi.h PATHS "${venv_dir}/include" NO_DEFAULT_PATH)
  find_library(PDEM_MPI_LIBRARY NAMES mpi PATHS "${venv_dir}/lib" NO_DEFAULT_PATH)
  find_program(PDEM_MPIEXEC NAMES mpirun mpiexec PATHS "${venv_dir}/bin" NO_DEFAULT_PATH)
  foreach(v PDEM_MPI_INCLUDE_DIR PDEM_MPI_LIBRARY PDEM_MPIEXEC)
    if(NOT ${v})
      pdem_fail("the wheel's MPICH (${v}) under ${venv_dir}: pip install mpich==5.0.2 into that venv")
    endif()
  endforeach()
endif()

foreach(v LAMMPS_INCLUDE_DIR LAMMPS_LIBRARY LAMMPS_LMP)
  if(NOT ${v})
    pdem_fail("${v} for the ${PDEM_HOST_KIND}")
  endif()
endforeach()

get_filename_component(lammps_libdir "${LAMMPS_LIBRARY}" DIRECTORY)
pdem_query_lmp("${LAMMPS_LMP}" "${lammps_libdir}")
if(NOT LAMMPS_SIZE_DEFINE)
  set(LAMMPS_SIZE_DEFINE LAMMPS_SMALLBIG)
  message(WARNING "PDEM: `lmp -h` named no integer-size macro; assuming the LAMMPS default SMALLBIG")
endif()

# A user host: take the MPI it reports, found by CMake's FindMPI (Open MPI on most clusters).
if(NOT PDEM_MPI_INCLUDE_DIR)
  find_package(MPI REQUIRED COMPONENTS CXX)
  list(GET MPI_CXX_INCLUDE_DIRS 0 PDEM_MPI_INCLUDE_DIR)
  # The C library (libmpi), not the C++ bindings that OMPI_SKIP_MPICXX leaves out.
  foreach(lib ${MPI_CXX_LIBRARIES})
    get_filename_component(name "${lib}" NAME)
    if(name MATCHES "^libmpi\\.so" OR (NOT PDEM_MPI_LIBRARY AND NOT name MATCHES "cxx"))
      set(PDEM_MPI_LIBRARY "${lib}")
    endif()
  endforeach()
  set(PDEM_MPIEXEC "${MPIEXEC_EXECUTABLE}")
  if(NOT PDEM_MPI_INCLUDE_DIR)
    pdem_fail("mpi.h of the MPI that ${LAMMPS_LMP} was built with (${LAMMPS_MPI_VENDOR})")
  endif()
endif()

# Open MPI refuses to start more ranks than cores, and to run as root, unless told.
set(PDEM_MPIEXEC_FLAGS "")
if(LAMMPS_MPI_VENDOR STREQUAL "OpenMPI")
  set(PDEM_MPIEXEC_FLAGS --oversubscribe)
  execute_process(COMMAND id -u OUTPUT_VARIABLE uid OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(uid STREQUAL "0")
    list(APPEND PDEM_MPIEXEC_FLAGS --allow-run-as-root)
  endif()
endif()

message(STATUS "PDEM host LAMMPS: ${LAMMPS_VERSION_STRING} (${LAMMPS_NUM_VERSION}), ${PDEM_HOST_KIND}")
message(STATUS "PDEM host headers: ${LAMMPS_INCLUDE_DIR}")
message(STATUS "PDEM host library: ${LAMMPS_LIBRARY}, lmp: ${LAMMPS_LMP}, ${LAMMPS_SIZE_DEFINE}")
message(STATUS "PDEM host MPI: ${LAMMPS_MPI_VENDOR}, mpi.h in ${PDEM_MPI_INCLUDE_DIR}, ${PDEM_MPIEXEC} ${PDEM_MPIEXEC_FLAGS}")
