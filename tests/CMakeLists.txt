# Tests by label: unit (kernels, parsers, models; some end-to-end runs still in
# mixed files), commands (the rig program run end to end: compare, calibrate,
# plan, the command line's conventions), physics (verification against theory,
# benchmarks and the peer engine), stress, browser.
include(GoogleTest)

function(rig_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sim rig_model sensors protocols GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE RIG_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             RIG_BINARY="$<TARGET_FILE:rig>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

rig_test(test_unit unit
  unit/test_contact_law.cpp unit/test_neighbor_list.cpp unit/test_scene_input.cpp unit/test_determinism.cpp
  unit/test_mount.cpp unit/test_sensor_chain.cpp unit/test_lvm.cpp unit/test_log_layouts.cpp unit/test_rig_as_built.cpp unit/test_acquisition.cpp unit/test_protocol.cpp unit/test_checkpoint.cpp unit/test_malformed_inputs.cpp unit/test_step_analysis.cpp unit/test_calibration.cpp unit/test_record_streaming.cpp
  unit/test_worker_choice.cpp unit/test_wide_law.cpp unit/test_sweep.cpp unit/test_demo_input.cpp)
rig_test(test_commands commands unit/test_compare.cpp unit/test_command_line.cpp)
add_dependencies(test_commands rig)
rig_test(test_physics physics
  physics/test_hertz_impact.cpp physics/test_restitution.cpp physics/test_chung_ooi.cpp
  physics/test_incline.cpp physics/test_energy.cpp physics/test_static_balance.cpp
  physics/test_liggghts_peer.cpp physics/test_shortcuts.cpp)
rig_test(test_stress stress stress/test_stability.cpp)
add_dependencies(test_unit rig)
target_include_directories(test_unit PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(test_unit PRIVATE ${HDF5_CXX_LIBRARIES})

# The demo page in Debian's headless Chromium through playwright-core (web/node_modules
# and chromium from scripts/setup): the page, its view and trace, live mode and the server.
find_program(NODE_EXECUTABLE node)
add_test(NAME DemoPage.InHeadlessChromium
         COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/web/tests/demo_page.test.mjs $<TARGET_FILE:rig>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/demo/tiny_demo.yaml ${CMAKE_BINARY_DIR}/demo_page_test)
set_tests_properties(DemoPage.InHeadlessChromium PROPERTIES LABELS browser TIMEOUT 400)

# Fuzz targets (clang only; built and run by scripts/fuzz, not by CI).
option(RIG_FUZZ "build the libFuzzer targets (needs clang)" OFF)
if(RIG_FUZZ)
  foreach(kind experiment scene lvm csv)
    add_executable(fuzz_${kind} fuzz/fuzz_inputs.cpp)
    target_compile_definitions(fuzz_${kind} PRIVATE RIG_FUZZ_TARGET="${kind}")
    target_include_directories(fuzz_${kind} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(fuzz_${kind} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${kind} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${kind} PRIVATE protocols sim sensors)
  endforeach()
endif()
