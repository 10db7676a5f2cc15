# protocols: to be built in its own issue; an interface library keeps the layout and
# dependency direction visible from the start.
add_library(protocols INTERFACE)
target_include_directories(protocols INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(protocols INTERFACE rig_model)
