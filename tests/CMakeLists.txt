# Tests by label, one folder each:
#   unit      the parts alone: kernels, parsers, models, formats (a few read back
#             one output of the rig program run on a tiny input);
#   runs      the filling protocol, scenes with sensors and sweeps run end to end;
#   commands  the rig program's subcommands and conventions (compare, calibrate,
#             plan, demo, validate on malformed files, the command line);
#   physics   verification against closed forms, Chung & Ooi and the peer engine;
#   stress    long stability runs; browser: the demo page in headless Chromium.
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
  unit/test_mount.cpp unit/test_geometry.cpp unit/test_sensor_chain.cpp unit/test_lvm.cpp unit/test_log_layouts.cpp
  unit/test_rig_as_built.cpp unit/test_experiment_file.cpp unit/test_checkpoint.cpp unit/test_step_analysis.cpp
  unit/test_calibration.cpp unit/test_record_streaming.cpp unit/test_worker_choice.cpp unit/test_wide_law.cpp
  unit/test_thread_team.cpp unit/test_statistics.cpp unit/test_key_tables.cpp)
rig_test(test_runs runs runs/test_filling.cpp runs/test_acquisition.cpp runs/test_sweep.cpp)
rig_test(test_commands commands
  commands/test_compare.cpp commands/test_command_line.cpp commands/test_demo_input.cpp commands/test_malformed_inputs.cpp
  commands/test_plan_campaign.cpp commands/test_compare_protocol.cpp commands/test_demo_docs.cpp
  commands/test_calibrate_outside.cpp)
rig_test(test_physics physics
  physics/test_hertz_impact.cpp physics/test_restitution.cpp physics/test_chung_ooi.cpp
  physics/test_incline.cpp physics/test_energy.cpp physics/test_static_balance.cpp
  physics/test_liggghts_peer.cpp physics/test_shortcuts.cpp)
rig_test(test_stress stress stress/test_stability.cpp)
foreach(t test_unit test_runs test_commands)
  add_dependencies(${t} rig)
  target_include_directories(${t} PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${t} PRIVATE ${HDF5_CXX_LIBRARIES})
endforeach()

# The demo page in Debian's headless Chromium through playwright-core (web/node_modules
# and chromium from scripts/setup): the page, its view and trace, live mode and the server.
find_program(NODE_EXECUTABLE node)
add_test(NAME DemoPage.InHeadlessChromium
         COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/web/tests/demo_page.test.mjs $<TARGET_FILE:rig>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/demo/tiny_demo.yaml ${CMAKE_BINARY_DIR}/demo_page_test)
set_tests_properties(DemoPage.InHeadlessChromium PROPERTIES LABELS browser TIMEOUT 400)

# An installed rig (cmake --install into a temporary prefix) runs the quick start
# from a directory outside the checkout, with the scripts and examples installed beside it.
add_test(NAME Install.QuickStartRunsFromOutsideTheCheckout
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/commands/installed_rig.sh ${CMAKE_BINARY_DIR})
set_tests_properties(Install.QuickStartRunsFromOutsideTheCheckout PROPERTIES LABELS commands TIMEOUT 300)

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
