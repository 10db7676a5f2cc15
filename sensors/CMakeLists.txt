# sensors: to be built in its own issue; an interface library keeps the layout and
# dependency direction visible from the start.
add_library(sensors INTERFACE)
target_include_directories(sensors INTERFACE ${PROJECT_SOURCE_DIR})
