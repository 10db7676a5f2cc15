# rig: to be built in its own issue; an interface library keeps the layout and
# dependency direction visible from the start.
add_library(rig_model INTERFACE)
target_include_directories(rig_model INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(rig_model INTERFACE sim)
