# protocols: experiment descriptions, filling protocols and the hopper; drives
# the rig (and through it the DEM core).
# The reference experiment is compiled in from examples/ (the one place it is written).
set(RIG_REFERENCE_FILE ${PROJECT_SOURCE_DIR}/examples/simulation/reference.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RIG_REFERENCE_FILE})
file(READ ${RIG_REFERENCE_FILE} RIG_REFERENCE_TEXT)
configure_file(reference_experiment.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/reference_experiment.cpp @ONLY)
add_library(protocols experiment.cpp experiment_fields.cpp experiment_checks.cpp hopper.cpp pour.cpp quiet_detector.cpp realization.cpp
            run_cost.cpp step_filling.cpp sweep.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/reference_experiment.cpp)
target_include_directories(protocols PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(protocols PUBLIC rig_model formats common)
