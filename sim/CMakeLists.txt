add_library(sim
  material.cpp particles.cpp neighbor_list.cpp dem_system.cpp timestep.cpp scene.cpp scene_sections.cpp worker_choice.cpp
  contact_forces.cpp team_split.cpp thread_team.cpp wall_contacts.cpp step_passes.cpp ballistic_flight.cpp dem_checks.cpp dem_state.cpp wide_law.cpp)
target_include_directories(sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim PUBLIC common common_input OpenMP::OpenMP_CXX PRIVATE PkgConfig::HWY)
