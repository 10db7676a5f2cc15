
configure_file(demo_assets.S.in ${CMAKE_CURRENT_BINARY_DIR}/demo_assets.S @ONLY)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/demo_assets.S PROPERTIES OBJECT_DEPENDS "${RIG_DEMO_BUNDLE};${RIG_DEMO_TEMPLATE}")

add_executable(rig main.cpp command_inputs.cpp run_outputs.cpp run_progress.cpp run_command.cpp validate_command.cpp sweep_command.cpp run_experiment.cpp sweep.cpp sweep_mpi.cpp campaign_outputs.cpp demo.cpp demo_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/demo_assets.S compare.cpp calibrate.cpp plan.cpp plan_campaign.cpp speed_probe.cpp)
target_include_directories(rig PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rig PRIVATE RIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RIG_VERSION="${PROJECT_VERSION}")
target_link_libraries(rig PRIVATE sim rig_model sensors protocols CLI11::CLI11 MPI::MPI_CXX PkgConfig::HTTPLIB)
target_include_directories(rig PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(rig PRIVATE ${HDF5_CXX_LIBRARIES})
add_dependencies(rig demo_bundle)

# `cmake --install build --prefix PREFIX`: the program, and beside it in
# PREFIX/share/rig/ the figure scripts and the example files it finds there.
install(TARGETS rig RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_run.py ${PROJECT_SOURCE_DIR}/scripts/plot_compare.py
              ${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py DESTINATION share/rig/scripts)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION share/rig/examples)
