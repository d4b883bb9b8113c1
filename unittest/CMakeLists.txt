# GoogleTest suite. laws/: pure physics, no LAMMPS. styles/: LAMMPS through its library interface.
find_package(GTest REQUIRED)

# Pure-law tests link nothing of LAMMPS.
file(GLOB PDEM_LAW_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/laws/test_*.cpp)
if(PDEM_LAW_TESTS)
  add_executable(test_laws ${PDEM_LAW_TESTS} $<TARGET_OBJECTS:pdem_rows>)
  target_link_libraries(test_laws PRIVATE pdem_laws GTest::gtest GTest::gtest_main)
  gtest_discover_tests(test_laws DISCOVERY_MODE PRE_TEST)
endif()

# A copy of the plugin that claims another LAMMPS version, to prove the refusal. Its name does not
# end in plugin.so, so LAMMPS_PLUGIN_PATH never auto-loads it.
pdem_add_plugin(pdem_wrong_version pdem-wrong-version 20000101)

add_library(pdem_harness STATIC harness/lammps_session.cpp)
target_include_directories(pdem_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/harness)
target_link_libraries(pdem_harness PUBLIC pdem_host GTest::gtest "${LAMMPS_LIBRARY}" "${PDEM_MPI_LIBRARY}")
target_compile_definitions(pdem_harness PUBLIC LAMMPS_LIB_MPI
  PDEM_PLUGIN_FILE="$<TARGET_FILE:pdemplugin>"
  PDEM_WRONG_VERSION_PLUGIN_FILE="$<TARGET_FILE:pdem_wrong_version>"
  PDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
get_filename_component(PDEM_LAMMPS_LIBDIR "${LAMMPS_LIBRARY}" DIRECTORY)
get_filename_component(PDEM_MPI_LIBDIR "${PDEM_MPI_LIBRARY}" DIRECTORY)
set(PDEM_TEST_RPATH "${PDEM_LAMMPS_LIBDIR};${PDEM_MPI_LIBDIR}")

# pdem_style_test(<name> <sources> [NP n]): one executable; run serially, and under mpirun -np n.
function(pdem_style_test name)
  cmake_parse_arguments(T "" "NP" "" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS} harness/test_main.cpp)
  target_link_libraries(${name} PRIVATE pdem_harness pdem_laws)
  set_target_properties(${name} PROPERTIES BUILD_RPATH "${PDEM_TEST_RPATH}")
  add_dependencies(${name} pdemplugin pdem_wrong_version)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600)
  if(T_NP)
    add_test(NAME ${name}_np${T_NP} COMMAND "${PDEM_MPIEXEC}" ${PDEM_MPIEXEC_FLAGS} -np ${T_NP} $<TARGET_FILE:${name}>)
    set_tests_properties(${name}_np${T_NP} PROPERTIES TIMEOUT 600 PROCESSORS ${T_NP})
  endif()
endfunction()

pdem_style_test(test_plugin styles/test_plugin.cpp)
pdem_style_test(test_plugin_refusal styles/test_plugin_refusal.cpp)
pdem_style_test(test_pair_pmb styles/test_pair_pmb.cpp NP 2)
pdem_style_test(test_pair_lps styles/test_pair_lps.cpp NP 2)
pdem_style_test(test_pair_hertz_mindlin styles/test_pair_hertz_mindlin.cpp NP 2)
pdem_style_test(test_fix_adapt styles/test_fix_adapt.cpp NP 2)
pdem_style_test(test_fix_wall styles/test_fix_wall.cpp NP 2)
pdem_style_test(test_pair_short_range styles/test_pair_short_range.cpp NP 2)
pdem_style_test(test_fix_damage styles/test_fix_damage.cpp NP 2)
pdem_style_test(test_stability styles/test_stability.cpp NP 2)
# 1 rank against 4 and 8 (oversubscribed on a 2-core machine): the impact scene before its first break.
foreach(np 4 8)
  add_test(NAME test_stability_np${np} COMMAND "${PDEM_MPIEXEC}" ${PDEM_MPIEXEC_FLAGS} -np ${np}
           $<TARGET_FILE:test_stability> --gtest_filter=Stability.ImpactAgreesOnOneAndManyRanksUntilTheFirstBondBreaks)
  set_tests_properties(test_stability_np${np} PROPERTIES TIMEOUT 600 PROCESSORS 2)
endforeach()
pdem_style_test(test_compute_fields styles/test_compute_fields.cpp NP 2)
pdem_style_test(test_compute_fragments styles/test_compute_fragments.cpp NP 2)
pdem_style_test(test_erosion_stream styles/test_erosion_stream.cpp NP 2)
target_include_directories(test_fix_damage PRIVATE "${PDEM_HDF5_INCLUDE_DIR}")
target_link_libraries(test_fix_damage PRIVATE "${PDEM_HDF5_LIBRARY}")
target_include_directories(test_compute_fragments PRIVATE "${PDEM_HDF5_INCLUDE_DIR}")
target_link_libraries(test_compute_fragments PRIVATE "${PDEM_HDF5_LIBRARY}")

# The launcher and the headline deck, as a user runs them.
add_test(NAME launcher_missing_plugin
  COMMAND ${CMAKE_COMMAND} -E env PDEM_BUILD_DIR=${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR}/unittest/decks/launcher_missing_plugin.sh ${PROJECT_SOURCE_DIR})

# summarize.py needs only the standard library: any python3 serves when the project venv is absent.
if(EXISTS "${PDEM_PYTHON}")
  set(PDEM_TOOLS_PYTHON "${PDEM_PYTHON}")
else()
  find_program(PDEM_TOOLS_PYTHON NAMES python3 REQUIRED)
endif()

# Example decks, run as a user runs them (the launcher, 2 MPI ranks). The headline deck checks its
# own result (summarize.py exits non-zero unless the wave speed matches the prediction).
add_test(NAME example_wave_bar_np2
  COMMAND bash -c "out=$(mktemp -d) && '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.wave_bar -log $out/log.lammps -screen none && '${PDEM_TOOLS_PYTHON}' summarize.py $out"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/wave-bar)
# The sphere-on-plate deck (a few steps) and the damage cross-section tool on the file it writes.
add_test(NAME example_sphere_plate_np2
  COMMAND bash -c "out=$(mktemp -d) && '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.sphere_plate -var steps 200 -var outdir $out -log none -screen none && '${PDEM_TOOLS_PYTHON}' '${PROJECT_SOURCE_DIR}/tools/pdem_damage_sections.py' $out/sphere_plate.h5 --steps all --out $out && test -s $out/sphere_plate_step_000000000200.png && grep -q 'step_000000000200/damage' $out/sphere_plate.xmf && '${PDEM_TOOLS_PYTHON}' -c \"import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])\" $out/sphere_plate.xmf"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/sphere-on-plate)
# The headline deck (the paper's normal impact, reduced) and its comparison: all four Table 1
# quantities must be within the tolerance stated in published.json (compare.py prints verdicts);
# with the field output on, and one field view drawn from it.
add_test(NAME example_normal_impact_np2
  COMMAND bash -c "out=$(mktemp -d) && '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.normal_impact -var pv no -var steps 1000 -var fields yes -var outdir $out -log $out/log.lammps -screen none && '${PDEM_TOOLS_PYTHON}' compare.py $out/log.lammps --png $out | tee $out/table && test $(grep -c 'PASS$' $out/table) -eq 4 && test -s $out/normal_impact_histories.png && '${PDEM_TOOLS_PYTHON}' '${PROJECT_SOURCE_DIR}/tools/pdem_damage_sections.py' $out/normal_impact_fields.h5 --steps 400 --field 'c_fld[1]' --axis z --at 0.006 --out $out && test -s $out/normal_impact_fields_c_fld_1_step_000000000400.png"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/normal-impact)
# The same plate under the paper's PD-SRRFM baseline (a PD sphere, pair pdem/short/range; 600 steps,
# past the first contact): it must touch, and as a conservative contact it cannot rebound faster
# than the 1 m/s it came at (the paper's column has 3.3 m/s; examples/normal-impact/README.md).
add_test(NAME example_normal_impact_srrfm_np2
  COMMAND bash -c "out=$(mktemp -d) && '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.normal_impact_srrfm -var pv no -var steps 600 -log $out/log.lammps -screen none && '${PDEM_TOOLS_PYTHON}' -c \"import sys; sys.path.insert(0, '${PROJECT_SOURCE_DIR}/tools'); from pdem.cases import normal_impact_rows as r; rows = r('$out/log.lammps'); f = max(x[3] for x in rows); v = rows[-1][2]; print('max force', f, 'N, final v_z', v, 'm/s'); sys.exit(0 if f > 100.0 and 0.0 < v <= 1.0 else 1)\""
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/normal-impact)
# The paper's oblique impact (case 2, reduced: no partial volumes, dt 2e-8 s): compare.py must pass
# all eight checked rows (normal force against Hertz, Coulomb bound, force reversal, tangential
# force against the rigid-lattice reference) and exit 0.
add_test(NAME example_oblique_impact_np2
  COMMAND bash -c "set -o pipefail && out=$(mktemp -d) && '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.oblique_impact -var pv no -var dt 2e-8 -var tmax 32e-6 -log $out/log.lammps -screen none && '${PDEM_TOOLS_PYTHON}' compare.py $out/log.lammps --png $out | tee $out/table && test $(grep -c 'PASS$' $out/table) -eq 8 && test -s $out/oblique_impact_forces.png"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/oblique-impact)
# The paper's laminated plates (case 4, reduced: -var size reduced), both laminates, then compare.py:
# it must exit 0 (no FAIL) with at least the eight PASS rows (geometry, damage in ply 1, Fig. 20's
# two statements) and draw the sections. "Deeper" and "broader" come out BOUND (both zones reach the
# back face and the rim of the reduced plate: README.md).
add_test(NAME example_laminated_plate_np2
  COMMAND bash -c "set -o pipefail && out=$(mktemp -d) && for lam in simple hybrid; do '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.laminated_plate -var size reduced -var laminate $lam -var nout 100000 -var outdir $out -log $out/log.$lam -screen none || exit 1; done && '${PDEM_TOOLS_PYTHON}' compare.py $out/laminated_simple.h5 $out/laminated_hybrid.h5 --png $out | tee $out/table && test $(grep -c 'PASS$' $out/table) -ge 8 && test -s $out/laminated_sections.png && test -s $out/laminated_ply2_top.png"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/laminated-plate)
# The full-size decks' restart path: a run made on 1 rank with restart files, continued on 2 ranks
# from the newer one, equals the run made in one go (steps, times, positions, damage:
# unittest/deck_restart_check.py states the tolerances). The reduced hybrid laminate, 6 + 6 us: dt
# sits at dtmax, where LAMMPS would lose elapsed time; a 12 x 6 mm brittle cylinder at 160 m/s with
# its base held, 0.8 + 0.8 us: friction (contact springs) and alpha go through the restart.
add_test(NAME example_laminated_plate_restart
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/deck_restart_check.py" in.laminated_plate
          laminated_hybrid.h5 6e-6 12e-6 20 -var size reduced -var laminate hybrid -var nout 20 -var nthermo 10
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/laminated-plate)
add_test(NAME example_brittle_cylinder_restart
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/deck_restart_check.py" in.brittle_cylinder
          brittle_cylinder.h5 0.8e-6 1.6e-6 20 -var speed 160 -var diam 0.012 -var thick 0.006 -var tsnap 2e-7
          -var dtmax 2e-8 -var pv no -var base fixed
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/brittle-cylinder)
# The paper's brittle cylinder (case 3, reduced: a 24 x 12 mm cylinder at the paper's spacing, 160 m/s,
# 5.5 us, no partial volumes, dt_max 2e-8 s, the stock material with alpha 0.25): compare.py must find
# the cone crack (its one checked row at one speed) and draw the cone fit, the 3D view and the sections
# (through y = 0 and at 22.5 deg to it, off the mirror planes).
add_test(NAME example_brittle_cylinder_np2
  COMMAND bash -c "set -o pipefail && out=$(mktemp -d) && '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.brittle_cylinder -var speed 160 -var diam 0.024 -var thick 0.012 -var tmax 5.5e-6 -var tsnap 1e-6 -var dtmax 2e-8 -var pv no -var outdir $out -log $out/log.lammps -screen none && '${PDEM_TOOLS_PYTHON}' compare.py $out --png $out | tee $out/table && test $(grep -c 'PASS$' $out/table) -eq 1 && test -s $out/cone_160ms.png && test -s $out/damage3d_160ms.png && test -s $out/sections_160ms.png && test -s $out/sections_160ms_22deg.png"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/brittle-cylinder)
# A horizon below one spacing ends the brittle-cylinder deck with its own error line, exit 1, before any atom.
add_test(NAME example_brittle_cylinder_bad_m
  COMMAND bash -c "out=$('${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -in in.brittle_cylinder -var m 0.5 -log none -echo none 2>&1); rc=$?; echo \"$out\" | tail -n 2; test $rc -eq 1 && echo \"$out\" | grep -q 'm (horizon in spacings) must be >= 1, got 0.5' && ! echo \"$out\" | grep -q 'Created .* atoms'"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/brittle-cylinder)
# Malformed restart variables of the two full-size decks end them with their own error line, exit 1.
add_test(NAME example_decks_bad_restart_args
  COMMAND ${PROJECT_SOURCE_DIR}/unittest/decks/bad_restart_args.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(example_decks_bad_restart_args PROPERTIES ENVIRONMENT PDEM_BUILD_DIR=${PROJECT_BINARY_DIR})
# The erosion-stream deck (reduced, defaults: four spheres at 30 m/s, normal incidence) checked by
# the sweep tool on its own log: counts, removed = inserted - present and target = main body +
# eroded mass at every thermo row, a finite rate, some erosion (seven PASS lines, exit 0).
add_test(NAME example_erosion_stream_np2
  COMMAND bash -c "out=$(mktemp -d) && '${PDEM_TOOLS_PYTHON}' '${PROJECT_SOURCE_DIR}/tools/erosion_sweep.py' --check --np 2 > $out/table; rc=$?; cat $out/table; test $rc -eq 0 && test $(grep -c ': PASS$' $out/table) -eq 7")
# Malformed deck variables end the deck with its own error line and exit status 1.
add_test(NAME example_erosion_stream_bad_args
  COMMAND ${PROJECT_SOURCE_DIR}/examples/erosion-stream/check_bad_args.sh)
set_tests_properties(example_wave_bar_np2 example_sphere_plate_np2 example_normal_impact_np2 example_normal_impact_srrfm_np2 example_oblique_impact_np2
  example_laminated_plate_np2 example_laminated_plate_restart example_brittle_cylinder_np2
  example_brittle_cylinder_restart example_erosion_stream_np2
  PROPERTIES PROCESSORS 2 TIMEOUT 300
  ENVIRONMENT PDEM_BUILD_DIR=${PROJECT_BINARY_DIR})
set_tests_properties(example_brittle_cylinder_bad_m PROPERTIES ENVIRONMENT PDEM_BUILD_DIR=${PROJECT_BINARY_DIR})
# tools/pdem_damage_extent.py against a synthetic snapshot whose depth, widths and per-ply volumes
# are known by hand.
add_test(NAME damage_extent_tool
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/test_damage_extent_tool.py")
set_tests_properties(damage_extent_tool PROPERTIES TIMEOUT 120)
# tools/pdem_profile.py and the plugin's section timers on the sphere-on-plate deck.
add_test(NAME profile_tool
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/test_profile_tool.py")

# The tools' shared package tools/pdem (logs, launcher runs, snapshots, lattice, flood fill) on
# synthetic data; its numpy/h5py parts are skipped where PDEM_TOOLS_PYTHON is a bare python3.
# The tools install as a package with console commands (pip install -e tools/, into a fresh venv).
add_test(NAME tools_install
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/decks/tools_install.sh" "${PROJECT_SOURCE_DIR}" "${PDEM_TOOLS_PYTHON}")
set_tests_properties(tools_install PROPERTIES TIMEOUT 300)
# The stock wheel's plain `lmp` loads PDEM through the tools' lammps.plugins entry point (wheel
# hosts only; skipped where the venv lacks the tools package).
if(PDEM_HOST_KIND MATCHES "^stock wheel")
  get_filename_component(pdem_venv_bin "${PDEM_PYTHON}" DIRECTORY)
  get_filename_component(pdem_venv "${pdem_venv_bin}" DIRECTORY)
  add_test(NAME wheel_entry_point
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/decks/wheel_entry_point.sh" "${PROJECT_SOURCE_DIR}" "${pdem_venv}"
            "${PROJECT_BINARY_DIR}")
  set_tests_properties(wheel_entry_point PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
add_test(NAME tools_package
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/test_tools_package.py")
set_tests_properties(tools_package PROPERTIES TIMEOUT 120 ENVIRONMENT PDEM_BUILD_DIR=${PROJECT_BINARY_DIR})

# Every registered style has a doc page in the LAMMPS manual's layout (standard library only).
add_test(NAME doc_pages
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/test_doc_pages.py")
# The same pages as reStructuredText for a LAMMPS manual build (tools/doc_to_rst.py).
add_test(NAME doc_rst
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/test_doc_rst.py")
set_tests_properties(profile_tool PROPERTIES TIMEOUT 120 ENVIRONMENT PDEM_BUILD_DIR=${PROJECT_BINARY_DIR})
# The cone-crack tool on synthetic point clouds with known cones (numpy, h5py, matplotlib: the venv).
if(EXISTS "${PDEM_PYTHON}")
  add_test(NAME cone_crack_tool
    COMMAND "${PDEM_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/test_cone_crack_tool.py")
  set_tests_properties(cone_crack_tool PROPERTIES TIMEOUT 120)
  # The XDMF sidecar of fix pdem/output read by meshio (and VTK where installed), snapshot by
  # snapshot as the HDF5 file holds it (the sphere-on-plate deck, 300 steps: 4 snapshots).
  add_test(NAME xdmf_readers
    COMMAND bash -c "out=$(mktemp -d) && '${PROJECT_SOURCE_DIR}/tools/pdem-lmp' -np 2 -in in.sphere_plate -var steps 300 -var outdir $out -log none -screen none && '${PDEM_PYTHON}' '${CMAKE_CURRENT_SOURCE_DIR}/xdmf_readers_check.py' $out/sphere_plate.xmf"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/examples/sphere-on-plate)
  set_tests_properties(xdmf_readers PROPERTIES TIMEOUT 300)
endif()
set_tests_properties(example_erosion_stream_bad_args PROPERTIES TIMEOUT 120 ENVIRONMENT PDEM_BUILD_DIR=${PROJECT_BINARY_DIR})

# Every style fed malformed input through the launcher: each case must end in a clear LAMMPS error.
add_test(NAME bad_input_sweep
  COMMAND "${PDEM_TOOLS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/bad_input_sweep.py" --build "${PROJECT_BINARY_DIR}")
set_tests_properties(bad_input_sweep PROPERTIES TIMEOUT 900)
