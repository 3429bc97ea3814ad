# Thin mains. plume-cli links core + the headless (OSMesa) context; plume links ui (GLFW's GL).
find_package(CLI11 QUIET)
add_executable(plume-cli plume_cli.cpp)
target_link_libraries(plume-cli PRIVATE plume_core plume_headless plume_warnings plume_sanitize)
if(PLUME_BUILD_APP)
  add_executable(plume plume_app.cpp)
  target_link_libraries(plume PRIVATE plume_ui plume_warnings plume_sanitize)
endif()
