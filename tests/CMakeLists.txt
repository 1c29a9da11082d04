# One Catch2 binary mirroring the source tree. Unit tests run first; the validation runs
# (tag [slow]) and the command-line contract tests run as their own ctest entries.
find_package(Catch2 2 REQUIRED)
add_executable(slosh_tests
  main.cpp
  engine/kernel_test.cpp
  engine/operators_test.cpp
  engine/neighbours_test.cpp
  engine/walls_test.cpp
  engine/hydrostatic_test.cpp
  engine/motion_test.cpp
  engine/tank_probes_test.cpp
  engine/probes_test.cpp
  engine/amg_test.cpp
  core/parallel_test.cpp
  geometry/closest_point_test.cpp
  geometry/isolate_test.cpp
  geometry/mesh_check_test.cpp
  geometry/winding_number_test.cpp
  scene/scene_test.cpp
  render/render_test.cpp
  render/compare_test.cpp
  render/run_reader_test.cpp
  render/run_fixture.cpp
  support.cpp
)
target_link_libraries(slosh_tests PRIVATE slosh_scene slosh_output slosh_engine slosh_render Catch2::Catch2)
target_include_directories(slosh_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(slosh_tests PRIVATE SLOSH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME unit COMMAND slosh_tests "~[slow]" --warn NoTests)
add_test(NAME validation COMMAND slosh_tests "[slow]" --warn NoTests)
# A hung test fails instead of holding CI to its 90 minutes: each takes under 2 minutes on this
# project's 2-core machine (unit about 70 s, validation about 10 s).
set_tests_properties(unit validation PROPERTIES TIMEOUT 900)
add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:slosh>)
add_test(NAME cli_run_contract COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_contract.sh $<TARGET_FILE:slosh>)
add_test(NAME hard_cases COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hard_cases.sh $<TARGET_FILE:slosh>)
add_test(NAME cli_check_mesh COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_mesh.sh $<TARGET_FILE:slosh>)
add_test(NAME cli_render COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/render.sh $<TARGET_FILE:slosh>)
add_test(NAME moving_tanks COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/moving_tanks.sh $<TARGET_FILE:slosh>)
add_test(NAME corner_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/corner_study_check.sh $<TARGET_FILE:slosh>)
# frames.xdmf as ParaView reads it: skipped (exit 77) where ParaView's pvbatch is not installed.
add_test(NAME paraview_open COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/paraview_check.sh $<TARGET_FILE:slosh>)
set_tests_properties(paraview_open PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME dambreak_experiment COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/dambreak_check.sh $<TARGET_FILE:slosh>)
# libFuzzer on the mesh import and checks (tests/fuzz/run_fuzz.sh builds it with clang++ beside
# this GCC build): 600 inputs from a fixed seed, about 25 s here, plus about a minute to compile the
# first time.
add_test(NAME fuzz_import COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${CMAKE_CURRENT_BINARY_DIR}/fuzz --runs 600)
set_tests_properties(fuzz_import PROPERTIES TIMEOUT 300)
set_tests_properties(unit validation cli_bad_input cli_run_contract cli_check_mesh cli_render hard_cases moving_tanks corner_study dambreak_experiment paraview_open PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")

# Speed against error (issue #7): the report tool at --quick size, and the micro-benchmarks
# (tests/bench) with their smoke test.
add_test(NAME speed_report_quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/speed_report_quick.sh $<TARGET_FILE:slosh>)
set_tests_properties(speed_report_quick PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" TIMEOUT 120)
add_subdirectory(bench)
