# protocols: experiment descriptions, filling protocols and the hopper; drives
# the rig (and through it the DEM core).
add_library(protocols experiment.cpp hopper.cpp run_cost.cpp step_filling.cpp sweep.cpp)
target_include_directories(protocols PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(protocols PUBLIC rig_model)
